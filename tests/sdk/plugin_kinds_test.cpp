// The plugin kinds are declared once (torsim/plugin_kinds.hpp); everything
// that lists them follows that table. Each test fails when a kind is added to
// the table and something does not follow: its name, CMake's list, the config
// key that chooses it and its default plugin, the plugins a run records, and
// the test kit's check for it (this file is built with -Werror=switch, so the
// kit's dispatch must name every kind).
#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "support/support.hpp"
#include "torsim/config.hpp"
#include "torsim/registry.hpp"
#include "torsim/run_file.hpp"
#include "torsim/testing/model_checks.hpp"

namespace torsim {
namespace {

TEST(PluginKinds, EachHasADistinctLowercaseNameThatFindsIt) {
  std::set<std::string> names;
  for (const PluginKindInfo& k : kPluginKinds) {
    EXPECT_TRUE(std::regex_match(k.name, std::regex("[a-z]+"))) << k.name;
    EXPECT_TRUE(names.insert(k.name).second) << k.name << " twice";
    EXPECT_EQ(plugin_kind_named(k.name), k.kind) << k.name;
    EXPECT_STREQ(to_string(k.kind), k.name);
    EXPECT_EQ(&info_of(k.kind), &k) << k.name << ": the table's rows follow the enum's values";
  }
  EXPECT_FALSE(plugin_kind_named("adhesion"));
  EXPECT_STREQ(to_string(static_cast<PluginKind>(kPluginKindCount)), "?");
}

TEST(PluginKinds, TheDocsListThemFromTheTable) {
  // docs/writing-plugins.md's table of the kinds: cmake --build build --target docs.
  EXPECT_EQ(test::generated_section("docs/writing-plugins.md", "plugin_kinds_markdown()"),
            plugin_kinds_markdown())
      << "regenerate with: cmake --build build --target docs";
}

TEST(PluginKinds, CMakeReadsTheSameKindsFromTheTable) {
  // TORSIM_PLUGIN_KINDS, what torsim_add_plugin(KIND ...) accepts and the
  // installed package says, is parsed from plugin_kinds.hpp by CMake.
  EXPECT_EQ(std::string(TORSIM_CMAKE_PLUGIN_KINDS), plugin_kind_names(";"));
}

TEST(PluginKinds, EachIsChosenByItsConfigKeyAndHasItsDefaultPlugin) {
  const std::string reference = config_reference_markdown();
  const RunConfig c = test::load("configs/paper-reference.yaml");
  for (const PluginKindInfo& k : kPluginKinds) {
    SCOPED_TRACE(k.name);
    const std::string row = "| `" + config_key(k.kind) + "` | {plugin, params} |";
    EXPECT_NE(reference.find(row), std::string::npos) << "docs/config.md has no row " << row;
    EXPECT_EQ(c.plugin(k.kind).kind, k.kind);
    EXPECT_FALSE(c.plugin(k.kind).name.empty());
    EXPECT_NO_THROW(test::registry().find(k.kind, k.default_plugin))
        << "the default plugin '" << k.default_plugin << "' is not shipped";
  }
}

TEST(PluginKinds, ARunRecordsOnePluginOfEachKindWithItsFile) {
  const RunConfig c = test::load("configs/paper-reference.yaml");
  const std::vector<LoadedPlugin> loaded = loaded_plugins(c, test::registry());
  ASSERT_EQ(loaded.size(), static_cast<std::size_t>(kPluginKindCount));
  for (int i = 0; i < kPluginKindCount; ++i) {
    EXPECT_EQ(loaded[static_cast<std::size_t>(i)].kind, kPluginKinds[i].name);
    EXPECT_FALSE(loaded[static_cast<std::size_t>(i)].file.empty()) << kPluginKinds[i].name;
  }
}

TEST(PluginKinds, TheKitChecksTheDefaultPluginOfEachKind) {
  for (const PluginKindInfo& k : kPluginKinds) {
    SCOPED_TRACE(k.name);
    const ParamSet defaults = default_params(test::registry().find(k.kind, k.default_plugin).params);
    const std::shared_ptr<PluginObject> o = test::registry().create(k.kind, k.default_plugin, defaults);
    ASSERT_EQ(o->kind(), k.kind);
    EXPECT_TRUE(testing::check_plugin(*o));
  }
}

}  // namespace
}  // namespace torsim
