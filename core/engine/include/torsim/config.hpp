// The run configuration: strict YAML loading and validation.
//
// Loading is strict: an unknown key, a duplicate key, a value of the wrong
// type or out of its range is a ConfigError naming the file, the line and
// the key path. Plugin parameters are validated against the plugin's own
// declaration (found through the Registry); omitted ones take their
// defaults, and the resolved configuration (every value, defaults included)
// can be written back as YAML.
//
// A config may derive from another: a file holding only
//   base: paper-ramps.yaml          # relative to this file
//   set: {contact.torsion: {plugin: spin-only}, t_end: 4}
//
// contact.friction: {mu: 1.0, patch: hertz} sets the friction budget: the
// friction demand every run reports (hand_system.hpp) and the limit surface
// of a slipping tangential model (contact.tangential, default rolling).
// is the base with those key paths set (applied like --set, in order).
//
// `--set key.path=value` overrides are applied to the YAML tree before
// validation; the value is parsed as YAML (`--set hand.bases=[[0,0,0],[0.1,0,0]]`),
// list elements are addressed by index (`task.schedule.1.t=2`).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "torsim/export.hpp"
#include "torsim/hand.hpp"
#include "torsim/params.hpp"
#include "torsim/plugin.hpp"

namespace torsim {

class Registry;

struct PluginChoice {
  std::string name;
  PluginKind kind = PluginKind::Normal;
  std::string version;
  ParamSet params;  ///< every declared parameter, defaults filled in
  std::vector<ParamSpec> specs;
};

/// How a ramp blends: linear, or minimum-jerk 10τ³ − 15τ⁴ + 6τ⁵.
enum class RampShape { Linear, MinJerk };

/// One change of the setpoints at time t; fields left out keep their value.
struct ScheduleEntry {
  double t = 0;
  std::optional<Vec3> position_offset;           ///< x_d − x̃(0) [m]
  std::optional<double> attitude;                ///< θ_d [rad]
  std::optional<std::array<double, 2>> torsion;  ///< q_13d, q_23d [rad]
  std::optional<double> grasp_force;             ///< f_d [N]
  double ramp = 0;  ///< 0: a step; > 0: reach the new values over this time [s]
  RampShape shape = RampShape::Linear;
};

struct RunConfig {
  std::string source;  ///< file the config came from
  HandParams hand;
  // scenario
  Vec3 object_position{0.05, 0.085, 0};
  std::string initial = "ik";  ///< "ik": tips placed at penetration; "joints": as given
  std::array<Vec3, 2> joints{Vec3(2.13, -1.64, 0), Vec3(1.01, 1.64, 0)};
  std::optional<double> initial_penetration;  ///< empty: equilibrium at the grasp force
  /// β_1, β_2 (docs/model.md §7): if set, the bases are moved along x so that the
  /// torsion axis of finger i makes β_i with the inward normal of its face.
  std::optional<std::array<double, 2>> approach_angle;
  double initial_noise = 0;  ///< std. dev. of a random offset of q_i3(0) [rad] (seeded)
  std::uint64_t seed = 1;    ///< seed of every random choice of the run
  // task
  double grasp_force = 0.5;
  std::vector<ScheduleEntry> schedule;
  // models: one PluginChoice per plugin kind (torsim/plugin_kinds.hpp), named
  // after it (normal, torsion, controller, integrator, tangential)
#define TORSIM_DETAIL_KIND_MEMBER(E, name, section, def, summary) PluginChoice name;
  TORSIM_PLUGIN_KINDS(TORSIM_DETAIL_KIND_MEMBER)
#undef TORSIM_DETAIL_KIND_MEMBER
  /// The choice of kind k.
  PluginChoice& plugin(PluginKind k);
  const PluginChoice& plugin(PluginKind k) const;
  std::string friction_patch = "hertz";  ///< contact.friction.patch: hertz (c = 3π/16) | uniform (2/3)
  /// What counts as converged (the run's settling times, docs/model.md).
  struct Convergence {
    double position = 5e-4;  ///< |x̃ − x_d| [m]
    double attitude = 5e-3;  ///< |θ̃ − θ_d| [rad]
    double torsion = 0.05;   ///< |q_i3 − q_i3d| [rad]
  } convergence;
  double t_end = 10;
  double output_dt = 1e-3;
  /// What a file records (output.*). Unset fields take the writer's default:
  /// a run file all variables in double precision, uncompressed; a study file
  /// the `standard` variables in single precision, compressed (level 1).
  struct Output {
    std::optional<std::vector<std::string>> variables;  ///< names ("all", "standard" expanded)
    std::optional<bool> single;        ///< time series as float32
    std::optional<int> compression;    ///< deflate level 0..9 (with shuffle)
    bool series = true;                ///< false: per-run summaries only (studies)
  } output;
  long max_steps = 20'000'000;  ///< a run taking more integrator steps is stopped as diverged
  std::vector<std::string> plugin_path;
};

/// The largest config or study file torsim reads [bytes]: a bigger one is
/// refused before it is parsed (YAML of that size is no hand-written config).
inline constexpr std::uintmax_t kMaxInputBytes = 4u << 20;
/// Reads a config or study file (`what` names it in messages: "config",
/// "study"): a regular file of at most kMaxInputBytes, opened without
/// blocking. A FIFO, device, socket or folder is refused before anything is
/// read (/dev/zero would be read until memory runs out, a FIFO would block
/// for ever), as is a file that is or grows larger than the limit.
TORSIM_API std::string read_input_file(const std::string& file, const char* what);
/// The most output samples a run may ask for (t_end / output.dt).
inline constexpr double kMaxSamples = 1e8;

struct Override {
  std::string path;
  std::string value;
  std::string origin;  ///< where it was given, for messages (empty: "--set path=value")
};
/// Parses "key.path=value".
TORSIM_API Override parse_override(const std::string& text);

/// Loads and validates a config file. Throws ConfigError or PluginError.
TORSIM_API RunConfig load_config(const std::string& file, const std::vector<Override>& overrides,
                                 const Registry& registry);
/// A config file with its `base:` chain resolved: the root config's text and
/// file, and the derived files' `set:` entries in order. Loading many configs
/// that differ only by overrides (a study's runs) resolves the file once.
struct ConfigFile {
  std::string file;                ///< as given (RunConfig::source)
  std::string root_text;           ///< the text of the config at the end of the base: chain
  std::string root_file;           ///< its file (messages, relative plugin_path)
  std::vector<Override> overrides; ///< the derived files' set: entries, outermost last
  std::vector<std::string> chain;  ///< `file`, then each base: in turn, `root_file` last
};
TORSIM_API ConfigFile resolve_config_file(const std::string& file);
/// load_config(file, overrides, registry) for a file resolved before: the same
/// RunConfig and the same errors.
TORSIM_API RunConfig load_config(const ConfigFile& file, const std::vector<Override>& overrides,
                                 const Registry& registry);
/// The same from YAML text (`name` is used in messages).
TORSIM_API RunConfig load_config_text(const std::string& text, const std::string& name,
                                      const std::vector<Override>& overrides,
                                      const Registry& registry);
/// A config given as YAML text that may derive from a file (`base:`), e.g. from
/// Python: as if `text` were the contents of a file called `name` (a relative
/// base or plugin_path is relative to name's folder; "<config>": the working
/// directory).
TORSIM_API RunConfig load_config_yaml(const std::string& text, const std::string& name,
                                      const std::vector<Override>& overrides,
                                      const Registry& registry);
TORSIM_API std::vector<std::string> config_yaml_plugin_path(const std::string& text,
                                                            const std::string& name,
                                                            const std::vector<Override>& overrides);
/// The plugin folders a config file lists under plugin_path (for building a Registry).
TORSIM_API std::vector<std::string> config_plugin_path(const std::string& file,
                                                       const std::vector<Override>& overrides);

/// The fully resolved configuration as YAML (every value, defaults included).
TORSIM_API std::string to_yaml(const RunConfig& c);
/// The config keys as a Markdown table (key, type, unit, valid values,
/// default, meaning), from the schema that drives load_config() and
/// to_yaml(): docs/config.md's reference section.
TORSIM_API std::string config_reference_markdown();

}  // namespace torsim
