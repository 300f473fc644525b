// Strict config loading: every error class names the file, the line and the key.
#include "torsim/config.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/support.hpp"
#include "torsim/error.hpp"
#include "torsim/study.hpp"

namespace torsim {
namespace {

std::string paper_text() {
  std::ifstream in(test::source_path("configs/paper.yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    std::vector<Override> o;
    for (const std::string& s : sets) o.push_back(parse_override(s));
    load_config_text(text, "bad.yaml", o, test::registry());
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "the config was accepted";
  return "";
}

using test::expect_contains;

TEST(Config, ThePaperConfigLoadsWithTableOneValues) {
  const RunConfig c = test::load("configs/paper.yaml");
  EXPECT_DOUBLE_EQ(c.hand.link_length[2], 0.024);
  EXPECT_DOUBLE_EQ(c.normal.params.real("k_f"), 2.0e5);
  EXPECT_EQ(c.torsion.name, "paper");
  EXPECT_EQ(c.torsion.params.choice("k_omega_scaling"), "area-scaled");
  EXPECT_EQ(test::load("configs/paper-literal.yaml").torsion.params.choice("k_omega_scaling"),
            "literal");
  EXPECT_EQ(c.schedule.size(), 4u);
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  const std::string t = replace(paper_text(), "  fingertip_radius:", "  fingertip_radus:");
  const std::string m = error_of(t);
  expect_contains(m, "bad.yaml:" + std::to_string(line_of(t, "fingertip_radus")) + ":");
  expect_contains(m, "hand.fingertip_radus: unknown key");
}

TEST(Config, UnknownPluginParameterListsTheDeclaredOnes) {
  const std::string t = replace(paper_text(), "      k_f: 2.0e5", "      k_ff: 2.0e5");
  const std::string m = error_of(t);
  expect_contains(m, "bad.yaml:" + std::to_string(line_of(t, "k_ff")) + ":");
  expect_contains(m, "contact.normal.params.k_ff: unknown key");
  expect_contains(m, "k_f [0, 1e+12]");
}

TEST(Config, DuplicateKeyIsAnError) {
  const std::string t = replace(paper_text(), "t_end: 10.0", "t_end: 10.0\nt_end: 5.0");
  const std::string m = error_of(t);
  expect_contains(m, "bad.yaml:" + std::to_string(line_of(t, "t_end: 5.0")) + ":");
  expect_contains(m, "t_end: duplicate key");
}

TEST(Config, WrongTypeNamesTheKey) {
  const std::string t = replace(paper_text(), "  mass: 0.0021", "  mass: heavy");
  const std::string m = error_of(t);
  expect_contains(m, "bad.yaml:" + std::to_string(line_of(t, "mass: heavy")) + ":");
  expect_contains(m, "object.mass: expected a number, got 'heavy'");
}

TEST(Config, WrongTypeOfPluginParameter) {
  const std::string t = replace(paper_text(), "k_omega_scaling: area-scaled", "k_omega_scaling: 3");
  const std::string m = error_of(t);
  expect_contains(m, "bad.yaml:" + std::to_string(line_of(t, "k_omega_scaling: 3")) + ":");
  expect_contains(
      m, "contact.torsion.params.k_omega_scaling: '3' is not one of {area-scaled, literal, lubkin}");
}

TEST(Config, OutOfRangeValueGivesTheValidRange) {
  const std::string t = replace(paper_text(), "      k_f: 2.0e5", "      k_f: -5");
  const std::string m = error_of(t);
  expect_contains(m, "bad.yaml:" + std::to_string(line_of(t, "k_f: -5")) + ":");
  expect_contains(m, "contact.normal.params.k_f: value -5 is out of range [0, 1e+12]");
}

TEST(Config, UnknownPluginListsTheAvailableOnes) {
  const std::string t = replace(paper_text(), "plugin: paper                # Eqs. (9)",
                                "plugin: papr                # Eqs. (9)");
  const std::string m = error_of(t);
  expect_contains(m, "bad.yaml:" + std::to_string(line_of(t, "plugin: papr")) + ":");
  expect_contains(
      m,
      "unknown torsion plugin 'papr'; available: coulomb-patch, lugre-spin, none, paper, "
      "paper-consistent, spin-only, viscous");
}

TEST(Config, YamlSyntaxErrorGivesTheLine) {
  const std::string m = error_of("hand:\n  link_lengths: [0.07, 0.03\nobject: {}\n");
  expect_contains(m, "bad.yaml:");
  expect_contains(m, "YAML syntax error");
}

TEST(Config, ARealValuedIntegerKeyIsAnErrorNamingTheKeyAndLine) {
  // Not truncated: `max_steps: 2.7` used to allow 2 steps.
  for (const std::string key : {"max_steps", "seed"}) {
    const std::string t = paper_text() + key + ": 2.7\n";
    const std::string m = error_of(t);
    expect_contains(m, "bad.yaml:" + std::to_string(line_of(t, key + ": 2.7")) + ":");
    expect_contains(m, ": " + key + ": expected an integer, got '2.7'");
    // An integral value in any notation is an integer.
    EXPECT_NO_THROW(load_config_text(paper_text() + key + ": 1e3\n", "ok.yaml", {}, test::registry()));
  }
  expect_contains(error_of(paper_text(), {"max_steps=100.5"}), "max_steps: expected an integer");
}

TEST(ConfigSchema, TheDocsReferenceIsTheSchema) {
  // docs/config.md's key table is generated from the schema that parses and
  // writes configs: regenerate it with `cmake --build build --target docs`.
  EXPECT_EQ(test::generated_section("docs/config.md", "config_reference_markdown()"),
            config_reference_markdown())
      << "regenerate with: cmake --build build --target docs";
}

TEST(ConfigSchema, EveryKeyOfTheResolvedConfigIsInTheSchemaAndReadsBack) {
  // to_yaml() writes every schema key; reading it back gives the same YAML.
  const RunConfig c = test::load("configs/paper.yaml", {"scenario.approach_angle=[0.4, 0.5]",
                                                       "output.precision=single",
                                                       "output.compression=3"});
  const std::string y = to_yaml(c);
  const std::string ref = config_reference_markdown();
  const YAML::Node root = YAML::Load(y);
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (it->second.IsMap() && key != "controller" && key != "integrator") {
      for (auto jt = it->second.begin(); jt != it->second.end(); ++jt)
        EXPECT_NE(ref.find("| `" + key + "." + jt->first.Scalar() + "` |"), std::string::npos)
            << key << "." << jt->first.Scalar();
    } else {
      EXPECT_NE(ref.find("| `" + key + "` |"), std::string::npos) << key;
    }
  }
  EXPECT_EQ(to_yaml(load_config_text(y, "resolved.yaml", {}, test::registry())), y);
}

TEST(Config, ScheduleTimesMustIncrease) {
  const std::string t = replace(paper_text(), "{t: 3.0, attitude", "{t: 0.5, attitude");
  expect_contains(error_of(t), "task.schedule.1: t: schedule times must increase");
}

TEST(Config, SetOverridesAnyValue) {
  const RunConfig c = test::load("configs/paper.yaml",
                                 {"contact.torsion.params.k_omega=250", "task.schedule.1.t=2.5",
                                  "hand.bases=[[0,0,0],[0.2,0,0]]", "integrator={plugin: rk4}"});
  EXPECT_DOUBLE_EQ(c.torsion.params.real("k_omega"), 250);
  EXPECT_DOUBLE_EQ(c.schedule[1].t, 2.5);
  EXPECT_DOUBLE_EQ(c.hand.base[1].x(), 0.2);
  EXPECT_EQ(c.integrator.name, "rk4");
  EXPECT_DOUBLE_EQ(c.integrator.params.real("dt"), 1e-4);  // rk4's default
}

TEST(Config, SetOfAnUnknownKeyIsAnError) {
  expect_contains(error_of(paper_text(), {"controller.params.kp_z=3"}),
                  "controller.params.kp_z: unknown key");
  expect_contains(error_of(paper_text(), {"no_equals_sign"}), "expected key.path=value");
  expect_contains(error_of(paper_text(), {"task.schedule.9.t=1"}), "past the end");
  // A value set on the command line is located as such, not by a line of the file.
  expect_contains(
      error_of(paper_text(), {"integrator.params.rtol=0"}),
      "bad.yaml (--set integrator.params.rtol=0): integrator.params.rtol: value 0 is out of range");
  // Switching plugin keeps the old plugin's parameters: they must fit the new one.
  expect_contains(error_of(paper_text(), {"integrator.plugin=rk4"}),
                  "integrator.params.rtol: unknown key");
}

TEST(Config, ResolvedYamlRoundTrips) {
  const RunConfig c = test::load("configs/paper.yaml", {"contact.torsion.params.k_omega=123"});
  const std::string y = to_yaml(c);
  const RunConfig d = load_config_text(y, "resolved.yaml", {}, test::registry());
  EXPECT_EQ(to_yaml(d), y);
  EXPECT_DOUBLE_EQ(d.torsion.params.real("k_omega"), 123);
  EXPECT_DOUBLE_EQ(d.integrator.params.real("dt_max"), 0.5);  // radau5's default, now explicit
}

}  // namespace
}  // namespace torsim

namespace torsim {
namespace {

TEST(Config, ADerivedConfigIsItsBaseWithItsSetEntries) {
  const RunConfig c = test::load("configs/spin-only.yaml");
  EXPECT_EQ(c.torsion.name, "spin-only");
  ASSERT_EQ(c.schedule.size(), 4u);
  EXPECT_DOUBLE_EQ(c.schedule[1].ramp, 0.1);             // from paper-ramps.yaml
  EXPECT_DOUBLE_EQ(c.normal.params.real("k_f"), 2.0e5);  // from paper.yaml
  EXPECT_EQ(test::load("configs/paper-literal.yaml").torsion.params.choice("k_omega_scaling"),
            "literal");
}

// Messages name the file the user gave (issue 36): a --set by it, and a line
// of a base it derives from with the chain to that base.
TEST(Config, MessagesOfADerivedConfigNameTheFileGivenAndItsChain) {
  const std::string given = test::source_path("configs/spin-only.yaml");
  const std::string ramps = test::source_path("configs/paper-ramps.yaml");
  const std::string root = test::source_path("configs/paper.yaml");
  auto error = [&](const std::string& set) {
    try {
      load_config(given, {parse_override(set)}, test::registry());
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    ADD_FAILURE() << "no error for --set " << set;
    return std::string();
  };
  const std::string bad_set = error("task.grasp_forc=1");
  EXPECT_EQ(bad_set.rfind(given + " (--set task.grasp_forc=1): task.grasp_forc: unknown key", 0), 0u)
      << bad_set;
  const std::string in_base = error("contact.normal.plugin=kelvin-voigt");
  EXPECT_EQ(in_base.rfind(given + " (base: " + ramps + " -> " + root + "): " + root + ":", 0), 0u)
      << in_base;
  EXPECT_NE(in_base.find("changed by " + given + " (--set contact.normal.plugin=kelvin-voigt)"),
            std::string::npos)
      << in_base;
}

// A plugin_path folder that does not exist is an error at its line, with the
// folder it resolved to (issue 36): not a silently empty search.
TEST(Config, APluginPathFolderThatDoesNotExistIsAnError) {
  const std::string dir =
      (std::filesystem::path(::testing::TempDir()) / "plugin_path_cfg").lexically_normal().string();
  std::filesystem::create_directories(dir + "/there");
  const std::string file = dir + "/c.yaml";
  std::ofstream(file) << "base: " << test::source_path("configs/paper.yaml")
                      << "\nset:\n  t_end: 1\n";
  std::ofstream(dir + "/root.yaml") << "t_end: 1\nplugin_path: [there, nowhere]\n";
  try {
    config_plugin_path(dir + "/root.yaml", {});
    FAIL();
  } catch (const ConfigError& e) {
    expect_contains(e.what(), dir + "/root.yaml:2:22: plugin_path: no folder " + dir +
                                  "/nowhere (a relative folder is taken from the root config's "
                                  "folder, " + dir + ")");
  }
  EXPECT_EQ(config_plugin_path(file, {parse_override("plugin_path=[" + dir + "/there]")}),
            std::vector<std::string>{dir + "/there"});
}

TEST(Config, AnErrorInADerivedConfigsSetNamesThatFileAndLine) {
  const std::string dir = ::testing::TempDir();
  const std::string file = dir + "/derived.yaml";
  std::ofstream(file) << "# derived\nbase: " << test::source_path("configs/paper.yaml")
                      << "\nset:\n  t_end: 5\n  contact.normal.params.k_f: -3\n";
  try {
    load_config(file, {}, test::registry());
    FAIL();
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(file + ":5:3: contact.normal.params.k_f: value -3 is out of range"),
              std::string::npos)
        << m;
  }
  std::ofstream(file) << "base: " << test::source_path("configs/paper.yaml") << "\nt_end: 3\n";
  try {
    load_config(file, {}, test::registry());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("t_end: unknown key"), std::string::npos) << e.what();
  }
}

// A study resolves its base file once (resolve_config_file) and loads each
// run from it: the same resolved config, and the same error at the same line,
// as loading the file each time.
TEST(Config, AFileResolvedOnceLoadsAsTheFileDoes) {
  const std::string file = test::source_path("configs/spin-only.yaml");
  const ConfigFile resolved = resolve_config_file(file);
  for (const std::vector<Override>& o :
       {std::vector<Override>{},
        std::vector<Override>{{"contact.torsion.params.k_omega", "100", "axis"}},
        std::vector<Override>{{"t_end", "2", ""}, {"output.dt", "0.01", ""}}}) {
    const RunConfig a = load_config(file, o, test::registry());
    const RunConfig b = load_config(resolved, o, test::registry());
    EXPECT_EQ(to_yaml(a), to_yaml(b));
    EXPECT_EQ(a.source, b.source);
  }
  auto error = [](auto&& load) {
    try {
      load();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::vector<Override> bad{{"contact.normal.params.k_f", "-3", "the study's axis 0"}};
  const std::string from_file = error([&] { load_config(file, bad, test::registry()); });
  EXPECT_NE(from_file.find("value -3 is out of range"), std::string::npos) << from_file;
  EXPECT_EQ(error([&] { load_config(resolved, bad, test::registry()); }), from_file);
}

TEST(Config, EveryShippedConfigLoadsWithPluginsThatExist) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::source_path("configs"))) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    try {
      // Loading validates every key, value and plugin (name and parameters).
      load_config(e.path().string(), {}, test::registry());
    } catch (const std::exception& ex) {
      ADD_FAILURE() << e.path() << ": " << ex.what();
    }
  }
  EXPECT_GE(n, 11);
}

}  // namespace
}  // namespace torsim

namespace torsim {
namespace {

TEST(ConfigBounds, AHugeConfigIsRefusedBeforeItIsParsed) {
  const std::string path = ::testing::TempDir() + "/huge.yaml";
  {
    std::ofstream f(path);
    f << "t_end: 1\nnot_a_key:\n";
    for (int i = 0; i < 600000; ++i) f << "  - 123456789\n";  // ~8 MB
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    test::registry();
    load_config(path, {}, test::registry());
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    expect_contains(e.what(), path);
    expect_contains(e.what(), "more than the 4194304");
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  std::remove(path.c_str());
}

TEST(ConfigBounds, AnOutputGridTooFineToHoldIsAnErrorAtItsKey) {
  const std::string m = error_of(paper_text(), {"output.dt=1e-9"});
  expect_contains(m, "output.dt");
  expect_contains(m, "1e+10 output samples");
}

}  // namespace
}  // namespace torsim

namespace torsim {
namespace {

TEST(ConfigBase, AMissingBaseAndACycleNameTheLineThatNamesThem) {
  const std::string dir =
      (std::filesystem::path(::testing::TempDir()) / "bases").lexically_normal().string();
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/a.yaml") << "# a\nbase: b.yaml\n";
  std::ofstream(dir + "/b.yaml") << "# b\n\nbase: a.yaml\n";
  std::ofstream(dir + "/c.yaml") << "# c\nbase: nowhere.yaml\n";
  try {
    load_config(dir + "/a.yaml", {}, test::registry());
    ADD_FAILURE() << "a cycle was accepted";
  } catch (const ConfigError& e) {
    expect_contains(e.what(), dir + "/b.yaml:3:7: base:");
    expect_contains(e.what(), "cycle (a.yaml -> b.yaml -> a.yaml)");
  }
  try {
    load_config(dir + "/c.yaml", {}, test::registry());
    ADD_FAILURE() << "a missing base was accepted";
  } catch (const ConfigError& e) {
    expect_contains(e.what(), dir + "/c.yaml:2:7: base: no config file");
    expect_contains(e.what(), "nowhere.yaml");
  }
}

}  // namespace
}  // namespace torsim

namespace torsim {
namespace {

TEST(ConfigBase, AnUnreachablePlacementNamesTheFileAndTheKey) {
  try {
    test::simulation("configs/paper.yaml", {"scenario.object_position=[0.05, 0.3, 0]"});
    ADD_FAILURE() << "an unreachable object was accepted";
  } catch (const Error& e) {
    expect_contains(e.what(), "configs/paper.yaml: scenario.object_position: finger 1 cannot reach");
  }
  // A penetration no fingertip has is blamed on itself, not on the object's position.
  try {
    test::simulation("configs/paper.yaml", {"scenario.initial_penetration=0.5"});
    ADD_FAILURE() << "a penetration of 0.5 m was accepted";
  } catch (const Error& e) {
    expect_contains(e.what(), "configs/paper.yaml: scenario.initial_penetration: 0.5 m is not within "
                              "the fingertip radius");
  }
}

}  // namespace
}  // namespace torsim

namespace torsim {
namespace {


// Swapping a model's plugin by --set under the old plugin's parameters: the
// message says the block holds the previous plugin's parameters and how to
// replace it; replacing the block as it says loads.
TEST(Config, ChangingAPluginBySetExplainsTheLeftoverParameters) {
  const std::string e = error_of(paper_text(), {"contact.torsion.plugin=viscous"});
  expect_contains(e, "contact.torsion.params.k_omega: unknown key");
  expect_contains(e, "plugin 'viscous' declares: b_omega");
  expect_contains(e, "contact.torsion.plugin was changed by bad.yaml (--set "
                     "contact.torsion.plugin=viscous), and contact.torsion.params still holds "
                     "the previous plugin's parameters: replace the whole block, e.g. --set "
                     "'contact.torsion={plugin: viscous}'");
  std::vector<Override> o = {parse_override("contact.torsion={plugin: viscous}")};
  EXPECT_EQ(load_config_text(paper_text(), "paper.yaml", o, test::registry()).torsion.name,
            "viscous");
  // a misspelt parameter of the file's own plugin gets no such hint
  const std::string typo = error_of(paper_text(), {"contact.torsion.params.k_omgea=1"});
  EXPECT_EQ(typo.find("was changed by"), std::string::npos) << typo;
}

}  // namespace
}  // namespace torsim

namespace torsim {
namespace {

// A base: name the OS refuses (longer than a file name may be) is a config
// error naming the line, not a std::filesystem exception (found by config_fuzz).
TEST(Config, ABaseNameTooLongForTheFileSystemIsAConfigError) {
  const std::string dir = ::testing::TempDir();
  const std::string file = dir + "/long_base.yaml";
  std::ofstream(file) << "base: " << std::string(5000, 'b') << ".yaml\n";
  try {
    load_config(file, {}, test::registry());
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    expect_contains(e.what(), "long_base.yaml:1:");
    expect_contains(e.what(), "base: no config file");
  }
}

// Input files are read bounded and without blocking (issue 35): a device
// such as /dev/zero would be read until memory runs out, a FIFO would block
// for ever; each is refused with what it is, before a byte is read, as a
// config, a study and a study's base.
TEST(InputFiles, ANonRegularFileIsRefusedBeforeAnythingIsRead) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("torsim-input-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string fifo = (dir / "config.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  struct Case {
    std::string path, what;
  };
  const auto t0 = std::chrono::steady_clock::now();
  for (const Case& c : {Case{"/dev/zero", "a device"}, Case{fifo, "a FIFO"},
                        Case{dir.string(), "a folder"}}) {
    SCOPED_TRACE(c.path);
    try {
      load_config(c.path, {}, test::registry());
      ADD_FAILURE() << "accepted as a config";
    } catch (const ConfigError& e) {
      expect_contains(e.what(), c.path + ": " + c.what + ", not a config file");
    }
    try {
      load_study(c.path);
      ADD_FAILURE() << "accepted as a study";
    } catch (const ConfigError& e) {
      expect_contains(e.what(), c.path + ": " + c.what + ", not a study file");
    }
    const std::string study = (dir / "study.yaml").string();
    std::ofstream(study) << "base: " << c.path << "\naxes:\n  - {key: t_end, values: [1]}\n";
    try {
      load_study(study);
      ADD_FAILURE() << "accepted as a study's base";
    } catch (const ConfigError& e) {  // the study's error, at the line naming the base
      expect_contains(e.what(), study + ":1:7: base: " + c.path + ": " + c.what);
    }
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5)) << "nothing blocks";
  std::filesystem::remove_all(dir);
}

TEST(InputFiles, AFileOverTheLimitIsRefusedWithItsSize) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("torsim-big-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << std::string(kMaxInputBytes + 1, '#');
  try {
    load_config(file.string(), {}, test::registry());
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    expect_contains(e.what(), std::to_string(kMaxInputBytes + 1) + " bytes, more than the " +
                                  std::to_string(kMaxInputBytes) + " a config file may have");
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace torsim
