// The plugin kinds, declared once. Everything that lists the kinds follows
// this table: the PluginKind enum and its names, the registry, the config
// keys that choose a plugin of each kind (`contact.normal`, `controller`,
// ...), the plugins a run file records, `torsim plugins --kind`, the Python
// module, CMake's torsim_add_plugin(KIND ...), the test kit's dispatch
// (torsim/testing/model_checks.hpp: check_plugin) and the docs generated
// from them. tests/sdk/plugin_kinds_test.cpp fails when a kind is missing
// from any of them.
//
// TORSIM_PLUGIN_KINDS(X) calls, for each kind in the order of PluginKind's
// values (a plugin's manifest records that value: a new kind goes last),
//   X(Enum, name, section, default_plugin, summary)
// with `name` the kind's word (a bare lowercase identifier), `section` the
// config section its key is in ("" for the top level: the key is the name)
// and `default_plugin` the plugin a config that names none gets. The
// interface a plugin of the kind implements says so itself
// (`static constexpr PluginKind kKind` in normal_model.hpp, ...).
// CMake reads the names from the lines below (cmake/TorsimPlugin.cmake):
// keep one X(...) per line.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#define TORSIM_PLUGIN_KINDS(X)                                                                    \
  X(Normal, normal, "contact", "lumped-quadratic",                                                \
    "the normal (indentation) contact model: the force f(dr, dr') along the normal")             \
  X(Torsion, torsion, "contact", "paper",                                                         \
    "the torsional contact model: the twist strain between fingertip and object")                \
  X(Controller, controller, "", "paper", "the controller: the joint torques of both fingers")    \
  X(Integrator, integrator, "", "dopri5", "the time integrator")                                   \
  X(Tangential, tangential, "contact", "rolling",                                                 \
    "the tangential contact model: the rolling constraint or a patch that slips")                \
  X(Shape, shape, "object", "box",                                                                \
    "the object's shape: the surface the fingertips touch, its curvature, and the inertia")

namespace torsim {

enum class PluginKind {
#define TORSIM_DETAIL_KIND_ENUM(E, name, section, def, summary) E,
  TORSIM_PLUGIN_KINDS(TORSIM_DETAIL_KIND_ENUM)
#undef TORSIM_DETAIL_KIND_ENUM
};

/// One row of the table.
struct PluginKindInfo {
  PluginKind kind;
  const char* name;            ///< "normal"
  const char* section;         ///< config section of its key ("" : top level)
  const char* default_plugin;  ///< the plugin a config gets when it names none
  const char* summary;
};

inline constexpr PluginKindInfo kPluginKinds[] = {
#define TORSIM_DETAIL_KIND_INFO(E, name, section, def, summary) \
  {PluginKind::E, #name, section, def, summary},
    TORSIM_PLUGIN_KINDS(TORSIM_DETAIL_KIND_INFO)
#undef TORSIM_DETAIL_KIND_INFO
};
inline constexpr int kPluginKindCount = static_cast<int>(std::size(kPluginKinds));

constexpr int index_of(PluginKind k) { return static_cast<int>(k); }
/// Whether k is one of the table's kinds (a manifest's value may be anything).
constexpr bool is_known(PluginKind k) { return index_of(k) >= 0 && index_of(k) < std::ssize(kPluginKinds); }
/// k's row (k must be known).
constexpr const PluginKindInfo& info_of(PluginKind k) { return kPluginKinds[index_of(k)]; }
/// "normal", "torsion", ... ("?" for a value no kind has).
constexpr const char* to_string(PluginKind k) { return is_known(k) ? info_of(k).name : "?"; }
/// The config key that chooses the plugin of kind k ("contact.normal", "controller").
inline std::string config_key(PluginKind k) {
  const PluginKindInfo& i = info_of(k);
  return *i.section ? std::string(i.section) + "." + i.name : std::string(i.name);
}
/// The kind called `name`, if any.
inline std::optional<PluginKind> plugin_kind_named(std::string_view name) {
  for (const PluginKindInfo& i : kPluginKinds)
    if (name == i.name) return i.kind;
  return std::nullopt;
}
/// The kinds' names joined by `sep` ("normal, torsion, ...").
inline std::string plugin_kind_names(std::string_view sep = ", ") {
  std::string s;
  for (const PluginKindInfo& i : kPluginKinds) s += (s.empty() ? "" : std::string(sep)) + i.name;
  return s;
}

/// docs/writing-plugins.md's table of the kinds (kind, config key, default
/// plugin, what it is), from the table.
inline std::string plugin_kinds_markdown() {
  std::string out = "| kind | chosen by | default | what it is |\n|---|---|---|---|\n";
  for (const PluginKindInfo& i : kPluginKinds)
    out += std::string("| `") + i.name + "` | `" + config_key(i.kind) + "` | `" + i.default_plugin +
           "` | " + i.summary + " |\n";
  return out;
}

}  // namespace torsim
