// Plugin discovery and loading: handshake, broken files, conflicts,
// exceptions, and the lifetime of what a plugin creates.
#include "torsim/registry.hpp"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include "support/support.hpp"
#include "torsim/error.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim {
namespace {

namespace fs = std::filesystem;

const PluginFailure* failure_for(const Registry& r, const std::string& fragment) {
  for (const PluginFailure& f : r.failures())
    if (f.file.find(fragment) != std::string::npos) return &f;
  return nullptr;
}

using test::expect_contains;

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("torsim-registry-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Registry, FindsEveryInTreePlugin) {
  const Registry& r = test::registry();
  EXPECT_TRUE(r.failures().empty());
  using V = std::vector<std::string>;
  EXPECT_EQ(r.names(PluginKind::Normal),
            (V{"hertz", "hunt-crossley", "kelvin-voigt", "lumped-quadratic"}));
  EXPECT_EQ(r.names(PluginKind::Torsion), (V{"coulomb-patch", "lugre-spin", "none", "paper",
                                             "paper-consistent", "spin-only", "viscous"}));
  EXPECT_EQ(r.names(PluginKind::Controller), (V{"oracle", "paper", "paper-no-torsion"}));
  EXPECT_EQ(r.names(PluginKind::Integrator), (V{"dopri5", "euler", "radau5", "rk4", "rodas"}));
}

TEST(Registry, UnknownPluginListsTheAvailableOnes) {
  try {
    test::registry().find(PluginKind::Torsion, "nope");
    FAIL();
  } catch (const PluginError& e) {
    expect_contains(e.what(),
                    "unknown torsion plugin 'nope'; available: coulomb-patch, lugre-spin");
  }
}

TEST(Registry, RefusesAPluginBuiltAgainstAnotherSdkVersionShowingBothSides) {
  const Registry r({TORSIM_BAD_PLUGIN_DIR});
  const PluginFailure* f = failure_for(r, "future-api");
  ASSERT_NE(f, nullptr);
  expect_contains(f->reason, "plugin has API version 99");
  expect_contains(f->reason, "this torsim has API version " + std::to_string(kApiVersion));
  EXPECT_THROW(r.find(PluginKind::Torsion, "future-api"), PluginError);
}

TEST(Registry, ASharedObjectWithoutEntryPointIsListedAsSuch) {
  const Registry r({TORSIM_BAD_PLUGIN_DIR});
  const PluginFailure* f = failure_for(r, "noentry");
  ASSERT_NE(f, nullptr);
  expect_contains(f->reason, "no 'torsim_plugin_entry' entry point");
}

TEST(Registry, ATruncatedFileIsAnErrorNotACrash) {
  const fs::path d = temp_dir("truncated");
  const std::string src = test::registry().find(PluginKind::Torsion, "paper").file;
  std::ifstream in(src, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  std::ofstream(d / "torsim-plugin-torsion-truncated.so", std::ios::binary) << head;
  const Registry r({d.string()});
  const PluginFailure* f = failure_for(r, "truncated");
  ASSERT_NE(f, nullptr);
  expect_contains(f->reason, "cannot load the shared object");
  fs::remove_all(d);
}

TEST(Registry, AFactoryThatThrowsGivesAnErrorNamingThePlugin) {
  const Registry r({TORSIM_BAD_PLUGIN_DIR});
  try {
    r.create(PluginKind::Torsion, "throwing-factory", ParamSet());
    FAIL();
  } catch (const PluginError& e) {
    expect_contains(e.what(), "torsion plugin 'throwing-factory'");
    expect_contains(e.what(), "failed to construct: no licence for this model");
  }
}

/// The paper run with one bad plugin (TORSIM_BAD_PLUGIN_DIR) set by `override`.
RunResult run_with_bad_plugin(const std::string& override) {
  const Registry r({TORSIM_BAD_PLUGIN_DIR});
  std::vector<Override> o = {parse_override(override)};
  Simulation sim = build_simulation(load_config(test::source_path("configs/paper-reference.yaml"), o, r), r);
  return run_simulation(sim);
}

TEST(Registry, AModelThatThrowsWhileRunningStopsTheRunNamingThePlugin) {
  const RunResult res = run_with_bad_plugin("contact.torsion={plugin: throwing-evaluate}");
  EXPECT_EQ(res.status, RunStatus::Failed);
  expect_contains(res.status_message,
                  "torsion plugin 'throwing-evaluate' threw: spin out of the model's range");
}

TEST(Registry, AShapeThatThrowsWhileRunningStopsTheRunNamingThePlugin) {
  // Its nearest point is called in the right-hand side (a curved shape).
  const RunResult res = run_with_bad_plugin("object.shape={plugin: throwing-ball}");
  EXPECT_EQ(res.status, RunStatus::Failed);
  expect_contains(res.status_message,
                  "shape plugin 'throwing-ball' threw: the point is off the patch I model");
}

TEST(Registry, AFlatShapeThatThrowsInTheFaceCheckStopsTheRunNamingThePlugin) {
  // A flat-faced shape's nearest point is asked after each step (the faces' edges).
  const RunResult res = run_with_bad_plugin("object.shape={plugin: throwing-box}");
  EXPECT_EQ(res.status, RunStatus::Failed);
  expect_contains(res.status_message,
                  "shape plugin 'throwing-box' threw: the point is off the patch I model");
  EXPECT_EQ(running_plugin(), nullptr) << "no plugin is left marked as running";
}

TEST(Registry, TwoFilesWithTheSameNameAreAConflictNamingBoth) {
  const Registry r({TORSIM_DUPLICATE_PLUGIN_DIR});
  try {
    r.find(PluginKind::Torsion, "paper");
    FAIL();
  } catch (const PluginError& e) {
    expect_contains(e.what(), "provided by more than one file");
    expect_contains(e.what(), "plugins/torsim-plugin-torsion-strain.so");
    expect_contains(e.what(), "duplicate/torsim-plugin-torsion-paper.so");
    // and what to do (issue 36)
    expect_contains(e.what(), "Keep one: remove the other file, or take its folder off "
                              "TORSIM_PLUGIN_PATH / plugin_path");
  }
}

// A manifest must agree with its file name and name the plugin with a
// lowercase identifier: each defect refused with both names.
TEST(Registry, AManifestWhoseNameDisagreesWithItsFileIsRefusedWithBothNames) {
  const Registry r({TORSIM_MISNAMED_PLUGIN_DIR});
  const PluginFailure* f = failure_for(r, "torsim-plugin-torsion-foo.so");
  ASSERT_NE(f, nullptr);
  expect_contains(f->reason, "the manifest says torsion plugin 'bar' but the file is named "
                             "torsim-plugin-torsion-foo.so: it must be torsim-plugin-torsion-bar.so");
  EXPECT_THROW(r.find(PluginKind::Torsion, "bar"), PluginError);
}

TEST(Registry, AManifestWhoseKindDisagreesWithItsFileIsRefusedWithBothKinds) {
  const Registry r({TORSIM_MISNAMED_PLUGIN_DIR});
  const PluginFailure* f = failure_for(r, "torsim-plugin-torsion-wrong-kind.so");
  ASSERT_NE(f, nullptr);
  expect_contains(f->reason, "the manifest says normal plugin 'wrong-kind' but the file is named "
                             "torsim-plugin-torsion-wrong-kind.so: it must be "
                             "torsim-plugin-normal-wrong-kind.so");
}

TEST(Registry, APluginNameThatIsNotALowercaseIdentifierIsRefused) {
  const Registry r({TORSIM_MISNAMED_PLUGIN_DIR});
  const PluginFailure* f = failure_for(r, "torsim-plugin-torsion-Bad_Name.so");
  ASSERT_NE(f, nullptr);
  expect_contains(f->reason, "the manifest names the plugin 'Bad_Name': a plugin name is a "
                             "lowercase identifier");
  for (const PluginInfo& p : r.plugins()) EXPECT_NE(p.name, "Bad_Name");
}

// A config naming a plugin whose file was refused (another SDK) hears why, not "unknown".
TEST(Registry, APluginRefusedForItsSdkIsReportedAsSuchWhenAConfigNamesIt) {
  const Registry r({TORSIM_BAD_PLUGIN_DIR});
  std::vector<Override> o = {parse_override("contact.torsion={plugin: future-api}")};
  try {
    load_config(test::source_path("configs/paper-reference.yaml"), o, r);
    FAIL();
  } catch (const ConfigError& e) {
    expect_contains(e.what(), "torsion plugin 'future-api' is in ");
    expect_contains(e.what(), "torsim-plugin-torsion-future-api.so, but torsim refused that file: "
                              "built against another torsim SDK");
    expect_contains(e.what(), "Rebuild the plugin against this SDK");
    EXPECT_EQ(std::string(e.what()).find("unknown torsion plugin"), std::string::npos) << e.what();
  }
}

// A plugin built as C++23 is refused with what to do: build it as C++20
// (issue 36); asked for by its name, the refusal is the message.
TEST(Registry, APluginBuiltAsCxx23IsToldToBuildAsCxx20) {
  const Registry r({TORSIM_CXX23_PLUGIN_DIR});
  ASSERT_EQ(r.failures().size(), 1u);
  const std::string why = r.failures()[0].reason;
  // __cplusplus of C++23 is 202100L under g++ 12, 202101L under clang 14
  expect_contains(why, "It was compiled as C++ 2021");
  expect_contains(why, "(__cplusplus), torsim as 202002L (C++20): build it with -std=c++20");
  EXPECT_EQ(why.find("Rebuild the plugin against this SDK"), std::string::npos) << why;
  try {
    r.find(PluginKind::Torsion, "cxx23");
    FAIL();
  } catch (const PluginError& e) {
    expect_contains(e.what(), "but torsim refused that file");
  }
}

// A name that no loaded file provides lists the files that were refused (a
// manifest name differing from its file name is then findable; issue 36).
TEST(Registry, AnUnknownNameListsTheRefusedLibraries) {
  const Registry r({TORSIM_CXX23_PLUGIN_DIR});
  try {
    r.find(PluginKind::Torsion, "named-otherwise");
    FAIL();
  } catch (const PluginError& e) {
    expect_contains(e.what(), "unknown torsion plugin 'named-otherwise'");
    expect_contains(e.what(), "torsim refused 1 library on that path, which may provide it: ");
    expect_contains(e.what(), "torsim-plugin-torsion-cxx23.so (built against another torsim SDK");
  }
}

TEST(Registry, FindsPluginsOnTorsimPluginPathThroughSymlinksOnce) {
  const fs::path d = temp_dir("path");
  fs::create_directory_symlink(TORSIM_BAD_PLUGIN_DIR, d / "link");
  ::setenv("TORSIM_PLUGIN_PATH", ((d / "link").string() + ":" + TORSIM_BAD_PLUGIN_DIR).c_str(), 1);
  const Registry r;
  ::unsetenv("TORSIM_PLUGIN_PATH");
  int n = 0;
  for (const PluginInfo& p : r.plugins()) n += p.name == "throwing-evaluate";
  EXPECT_EQ(n, 1);  // the same file through a symlink and directly: loaded once
  EXPECT_NO_THROW(r.find(PluginKind::Torsion, "throwing-evaluate"));
  fs::remove_all(d);
}

/// Whether a shared object is loaded in this process (without loading it).
bool loaded(const std::string& file) {
  void* h = ::dlopen(file.c_str(), RTLD_LAZY | RTLD_NOLOAD);
  if (h) ::dlclose(h);
  return h != nullptr;
}

TEST(Registry, ObjectsKeepTheirLibraryLoadedAfterTheRegistryIsGone) {
  // A plugin no other live registry of this process holds (the in-tree ones
  // stay loaded by test::registry()).
  std::string file;
  std::shared_ptr<TorsionModel> m;
  {
    const Registry r({TORSIM_BAD_PLUGIN_DIR});
    file = r.find(PluginKind::Torsion, "throwing-evaluate").file;
    m = r.create_as<TorsionModel>(PluginKind::Torsion, "throwing-evaluate", ParamSet());
  }
  EXPECT_TRUE(loaded(file)) << "the object's library was unloaded with the registry";
  ContactState c;
  c.radius = 0.015;
  EXPECT_EQ(m->evaluate(c, {}, {}).energy, 0.0);  // its code is still there
  m.reset();
  EXPECT_FALSE(loaded(file)) << "the last object gone, the library should be unloaded";
}

/// XDG_CACHE_HOME set to an empty folder of its own for a scope (the probe
/// cache starts empty), restored after.
class FreshCache {
 public:
  explicit FreshCache(const std::string& name) : dir_(temp_dir(name)) {
    if (const char* old = std::getenv("XDG_CACHE_HOME")) old_ = old;
    ::setenv("XDG_CACHE_HOME", dir_.c_str(), 1);
  }
  ~FreshCache() {
    if (old_)
      ::setenv("XDG_CACHE_HOME", old_->c_str(), 1);
    else
      ::unsetenv("XDG_CACHE_HOME");
    fs::remove_all(dir_);
  }

 private:
  fs::path dir_;
  std::optional<std::string> old_;
};

TEST(Registry, ALibraryChangedSinceItWasListedIsLoadedAgainNotTrusted) {
  // Its identity (device, inode, size, modification time) changed: it is
  // probed and checked again as any new file.
  const FreshCache cache("changed");
  const fs::path d = temp_dir("changed-lib");
  const fs::path plugin = d / "torsim-plugin-torsion-throwing-evaluate.so";
  fs::copy_file(fs::path(TORSIM_BAD_PLUGIN_DIR) / plugin.filename(), plugin);
  { EXPECT_NO_THROW(Registry({d.string()}).find(PluginKind::Torsion, "throwing-evaluate")); }
  fs::remove(plugin);  // another library under its name
  fs::copy_file(fs::path(Registry::default_plugin_dir()) / "torsim-plugin-torsion-viscous.so",
                plugin);
  const Registry r({d.string()});
  const PluginFailure* f = failure_for(r, d.string());
  ASSERT_NE(f, nullptr) << "the changed file was listed from the cache";
  expect_contains(f->reason, "the manifest says torsion plugin 'viscous'");
  fs::remove_all(d);
}

}  // namespace
}  // namespace torsim
