#include "torsim/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "torsim/error.hpp"
#include "torsim/registry.hpp"
#include "torsim/run_writer.hpp"
#include "torsim/simulation.hpp"
#include "yaml_reader.hpp"

namespace torsim {
namespace {

using detail::join;
using detail::MapReader;
using detail::where;

ParamValue read_param(const MapReader& m, const YAML::Node& n, const ParamSpec& s) {
  const std::string key = s.name;
  const std::string loc = m.locate(n, m.full(key));
  switch (s.type) {
    case ParamType::Real: {
      const double v = m.to_real(n, key);
      if (v < s.min || v > s.max) {
        std::ostringstream o;
        o << loc << "value " << v << " is out of range " << describe_range(s)
          << (s.unit.empty() ? "" : " " + s.unit);
        throw ConfigError(o.str());
      }
      return v;
    }
    case ParamType::Integer: {
      std::int64_t v = 0;
      try {
        if (!n.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "");
        v = n.as<std::int64_t>();
      } catch (const YAML::Exception&) {
        throw ConfigError(loc + "expected an integer");
      }
      if (static_cast<double>(v) < s.min || static_cast<double>(v) > s.max)
        throw ConfigError(loc + "value " + std::to_string(v) + " is out of range " +
                          describe_range(s));
      return v;
    }
    case ParamType::Boolean: {
      try {
        if (!n.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "");
        return n.as<bool>();
      } catch (const YAML::Exception&) {
        throw ConfigError(loc + "expected true or false");
      }
    }
    case ParamType::Choice: {
      const std::string v = n.IsScalar() ? n.Scalar() : std::string();
      if (std::find(s.choices.begin(), s.choices.end(), v) == s.choices.end())
        throw ConfigError(loc + "'" + v + "' is not " + describe_range(s));
      return v;
    }
  }
  return 0.0;
}

PluginChoice read_plugin(MapReader& parent, const std::string& key, PluginKind kind,
                         const std::string& def, const Registry& reg) {
  MapReader m = parent.map(key);
  PluginChoice c;
  c.kind = kind;
  c.name = m.word("plugin", def, {});
  const PluginInfo* info = nullptr;
  try {
    info = &reg.find(kind, c.name);
  } catch (const PluginError& e) {
    m.fail_key("plugin", e.what());
  }
  c.version = info->version;
  c.specs = info->params;
  c.params = default_params(c.specs);
  MapReader p = m.map("params");
  std::vector<std::string> declared;
  for (const ParamSpec& s : c.specs) {
    declared.push_back(s.name + " " + describe_range(s));
    if (const YAML::Node* n = p.take(s.name)) c.params.set(s.name, read_param(p, *n, s));
  }
  try {
    p.finish();
  } catch (const ConfigError& e) {
    std::string hint;
    if (const std::string by = m.origin_of("plugin"); !by.empty())
      // The plugin was swapped by --set/set: under the old plugin's parameters.
      hint = ". " + m.full("plugin") + " was changed by " + by + ", and " + m.full("params") +
             " still holds the previous plugin's parameters: replace the whole block, e.g. --set '" +
             m.path() + "={plugin: " + c.name + "}' (every parameter at its default) or --set '" +
             m.path() + "={plugin: " + c.name + ", params: {...}}'";
    throw ConfigError(std::string(e.what()) + "; plugin '" + c.name + "' declares: " +
                      (declared.empty() ? std::string("no parameters") : join(declared)) + hint);
  }
  m.finish();
  return c;
}

/// A slipping tangential model with a torsion model that is itself a patch
/// friction law is an error at contact.tangential.plugin.
void check_combination(const RunConfig& c, const Registry& reg, const MapReader& tangential) {
  const auto tan = reg.create_as<TangentialModel>(PluginKind::Tangential, c.tangential.name,
                                                  c.tangential.params);
  const auto tor =
      reg.create_as<TorsionModel>(PluginKind::Torsion, c.torsion.name, c.torsion.params);
  try {
    check_slip_coupling(*tan, c.tangential.name, *tor, c.torsion.name);
  } catch (const Error& e) {
    tangential.fail_key("plugin", e.what());
  }
}

void apply_override(YAML::Node& root, const Override& o) {
  std::vector<std::string> parts;
  std::stringstream ss(o.path);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (part.empty()) throw ConfigError("--set " + o.path + ": empty key in the path");
    parts.push_back(part);
  }
  if (parts.empty()) throw ConfigError("--set: empty key path");
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set " + o.path + ": cannot parse value '" + o.value + "': " + e.msg);
  }
  YAML::Node cur = root;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const bool last = i + 1 == parts.size();
    const std::string& k = parts[i];
    if (cur.IsSequence()) {
      std::size_t idx = 0;
      try {
        idx = std::stoul(k);
      } catch (...) {
        throw ConfigError("--set " + o.path + ": '" + k + "' is not a list index");
      }
      if (idx >= cur.size())
        throw ConfigError("--set " + o.path + ": index " + k + " is past the end of a list of " +
                          std::to_string(cur.size()));
      if (last) {
        cur[idx] = value;
      } else {
        YAML::Node next = cur[idx];
        cur.reset(next);
      }
      continue;
    }
    if (!cur.IsMap() && !cur.IsNull())
      throw ConfigError("--set " + o.path + ": '" + parts[i - 1] + "' is not a mapping");
    if (last) {
      cur[k] = value;
    } else {
      if (!cur[k]) cur[k] = YAML::Node(YAML::NodeType::Map);
      YAML::Node next = cur[k];
      cur.reset(next);
    }
  }
}

YAML::Node parse(const std::string& text, const std::string& name,
                 const std::vector<Override>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(name + ": the config must be a YAML mapping");
  for (const Override& o : overrides) apply_override(root, o);
  return root;
}

std::string read_file(const std::string& file) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (!ec && size > kMaxInputBytes)
    throw ConfigError(file + ": " + std::to_string(size) + " bytes, more than the " +
                      std::to_string(kMaxInputBytes) + " a config file may have");
  std::ifstream in(file);
  if (!in) throw ConfigError(file + ": cannot open the config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> plugin_dirs(const YAML::Node& root, const std::string& file) {
  std::vector<std::string> dirs;
  const YAML::Node n = root["plugin_path"];
  if (!n) return dirs;
  if (!n.IsSequence())
    throw ConfigError(where(file, n) + ": plugin_path: expected a list of folders");
  const std::filesystem::path base = std::filesystem::path(file).parent_path();
  for (const YAML::Node& d : n) {
    if (!d.IsScalar()) throw ConfigError(where(file, d) + ": plugin_path: expected a folder name");
    std::filesystem::path p(d.Scalar());
    dirs.push_back((p.is_absolute() ? p : base / p).lexically_normal().string());
  }
  return dirs;
}

// ---------------------------------------------------------------------------
// The config schema: every key of a run config, declared once. build() reads
// the keys in this order, to_yaml() writes them in it (the resolved config of
// every file), config_reference_markdown() documents them.

void emit_vec(YAML::Emitter& e, const double* v, int n) {
  e << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < n; ++i) e << v[i];
  e << YAML::EndSeq;
}
void emit_plugin(YAML::Emitter& e, const char* key, const PluginChoice& p) {
  e << YAML::Key << key << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "plugin" << YAML::Value << p.name;
  e << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : p.params.values()) {
    e << YAML::Key << k << YAML::Value;
    if (const auto* d = std::get_if<double>(&v))
      e << *d;
    else if (const auto* i = std::get_if<std::int64_t>(&v))
      e << *i;
    else if (const auto* b = std::get_if<bool>(&v))
      e << *b;
    else
      e << std::get<std::string>(v);
  }
  e << YAML::EndMap << YAML::EndMap;
}

struct ReadContext {
  const Registry& reg;
  const std::shared_ptr<const detail::Source>& src;
};

enum class KeyType { Real, Integer, Reals, Word, Plugin, Custom };

struct ConfigKey {
  const char* section;  ///< "" (top level), "hand", ...
  const char* key;
  KeyType type;
  const char* unit;
  double lo, hi;        ///< valid range (Real, Integer, Reals)
  const char* doc;
  int n = 0;                                    ///< Reals: count
  double* (*reals)(RunConfig&) = nullptr;       ///< Real, Reals
  long long (*get_int)(const RunConfig&) = nullptr;   ///< Integer
  void (*set_int)(RunConfig&, long long) = nullptr;   ///< Integer
  std::string* (*word)(RunConfig&) = nullptr;  ///< Word
  const char* choices = "";                     ///< Word: "a|b"; Plugin: the default plugin
  PluginKind kind = PluginKind::Normal;  ///< Plugin: its kind (RunConfig::plugin)
  // Custom: its own reading, writing and documentation.
  void (*read)(RunConfig&, MapReader&, const ReadContext&) = nullptr;
  void (*write)(YAML::Emitter&, const RunConfig&) = nullptr;
  const char* type_doc = "";
  const char* default_doc = "";
};

std::vector<std::string> split_choices(const char* c) {
  std::vector<std::string> v;
  std::stringstream ss(c);
  for (std::string w; std::getline(ss, w, '|');) v.push_back(w);
  return v;
}

void read_vec3_pair(MapReader& m, const char* key, std::array<Vec3, 2>& v, const char* what) {
  if (const YAML::Node* b = m.take(key)) {
    if (!b->IsSequence() || b->size() != static_cast<std::size_t>(kFingers)) m.fail(*b, std::string(key) + ": " + what);
    for (int i = 0; i < kFingers; ++i) {
      auto a = m.reals_of<3>((*b)[i], std::string(key) + "[" + std::to_string(i) + "]", -10, 10);
      v[i] = Vec3(a[0], a[1], a[2]);
    }
  }
}
void write_vec3_pair(YAML::Emitter& e, const char* key, const std::array<Vec3, 2>& v) {
  e << YAML::Key << key << YAML::Value << YAML::BeginSeq;
  for (const Vec3& b : v) emit_vec(e, b.data(), 3);
  e << YAML::EndSeq;
}

void read_schedule(RunConfig& c, MapReader& t, const ReadContext& ctx) {
  const YAML::Node* sch = t.take("schedule");
  if (!sch) return;
  if (!sch->IsSequence()) t.fail(*sch, "schedule: expected a list of setpoint changes");
  double last = -1;
  for (std::size_t i = 0; i < sch->size(); ++i) {
    MapReader e((*sch)[i], t.full("schedule." + std::to_string(i)), ctx.src);
    ScheduleEntry s;
    const YAML::Node& tn = e.require("t");
    s.t = e.to_real(tn, "t");
    e.check_range(tn, "t", s.t, 0, 1e9);
    if (s.t <= last) e.fail(tn, "t: schedule times must increase");
    last = s.t;
    if (e.has("position_offset")) s.position_offset = e.vec3("position_offset", Vec3::Zero());
    if (e.has("attitude")) s.attitude = e.real("attitude", 0, -10, 10);
    if (e.has("torsion")) s.torsion = e.reals<2>("torsion", {0, 0}, -1e4, 1e4);
    if (e.has("grasp_force")) s.grasp_force = e.real("grasp_force", 0, 0, 1e4);
    s.ramp = e.real("ramp", 0, 0, 1e6);
    s.shape = e.word("shape", "linear", {"linear", "min-jerk"}) == "min-jerk" ? RampShape::MinJerk
                                                                               : RampShape::Linear;
    e.finish();
    if (!c.schedule.empty() && c.schedule.back().t + c.schedule.back().ramp > s.t)
      e.fail(tn, "t: starts before the previous entry's ramp ends (at " +
                     std::to_string(c.schedule.back().t + c.schedule.back().ramp) + " s)");
    c.schedule.push_back(s);
  }
}
void write_schedule(YAML::Emitter& e, const RunConfig& c) {
  e << YAML::Key << "schedule" << YAML::Value << YAML::BeginSeq;
  for (const ScheduleEntry& s : c.schedule) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "t" << YAML::Value << s.t;
    if (s.position_offset) {
      e << YAML::Key << "position_offset" << YAML::Value;
      emit_vec(e, s.position_offset->data(), 3);
    }
    if (s.attitude) e << YAML::Key << "attitude" << YAML::Value << *s.attitude;
    if (s.torsion) {
      e << YAML::Key << "torsion" << YAML::Value;
      emit_vec(e, s.torsion->data(), 2);
    }
    if (s.grasp_force) e << YAML::Key << "grasp_force" << YAML::Value << *s.grasp_force;
    if (s.ramp > 0) {
      e << YAML::Key << "ramp" << YAML::Value << s.ramp;
      e << YAML::Key << "shape" << YAML::Value
        << (s.shape == RampShape::MinJerk ? "min-jerk" : "linear");
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
}

void read_variables(RunConfig& c, MapReader& o, const ReadContext&) {
  const YAML::Node* v = o.take("variables");
  if (!v) return;
  const std::vector<std::string> known = run_variable_names();
  std::vector<std::string> names;
  auto add = [&](const YAML::Node& n) {
    const std::string name = n.IsScalar() ? n.Scalar() : std::string();
    if (name == "all") {
      names.insert(names.end(), known.begin(), known.end());
    } else if (name == "standard") {
      names.insert(names.end(), standard_variables().begin(), standard_variables().end());
    } else if (std::find(known.begin(), known.end(), name) != known.end()) {
      names.push_back(name);
    } else {
      o.fail_key("variables",
                 "'" + name + "' is not a variable (all, standard, or: " + join(known) + ")");
    }
  };
  if (v->IsSequence()) {
    for (const YAML::Node& n : *v) add(n);
  } else {
    add(*v);
  }
  std::vector<std::string> unique;
  for (const std::string& n : names)
    if (std::find(unique.begin(), unique.end(), n) == unique.end()) unique.push_back(n);
  c.output.variables = unique;
}

#define TORSIM_REAL(expr) +[](RunConfig& c) -> double* { return &(expr); }
#define TORSIM_REALS(expr) +[](RunConfig& c) -> double* { return (expr).data(); }

const std::vector<ConfigKey>& config_schema() {
  static const std::vector<ConfigKey> keys = [] {
    std::vector<ConfigKey> k;
    auto real = [&](const char* sec, const char* key, const char* unit, double lo, double hi,
                    double* (*acc)(RunConfig&), const char* doc) {
      ConfigKey e{sec, key, KeyType::Real, unit, lo, hi, doc};
      e.reals = acc;
      k.push_back(e);
    };
    auto reals = [&](const char* sec, const char* key, int n, const char* unit, double lo,
                     double hi, double* (*acc)(RunConfig&), const char* doc) {
      ConfigKey e{sec, key, KeyType::Reals, unit, lo, hi, doc};
      e.n = n;
      e.reals = acc;
      k.push_back(e);
    };
    auto custom = [&](const char* sec, const char* key, const char* type, const char* unit,
                      const char* def, void (*rd)(RunConfig&, MapReader&, const ReadContext&),
                      void (*wr)(YAML::Emitter&, const RunConfig&), const char* doc) {
      ConfigKey e{sec, key, KeyType::Custom, unit, 0, 0, doc};
      e.read = rd;
      e.write = wr;
      e.type_doc = type;
      e.default_doc = def;
      k.push_back(e);
    };
    auto word = [&](const char* sec, const char* key, const char* choices,
                    std::string* (*acc)(RunConfig&), const char* doc) {
      ConfigKey e{sec, key, KeyType::Word, "", 0, 0, doc};
      e.word = acc;
      e.choices = choices;
      k.push_back(e);
    };
    auto integer = [&](const char* sec, const char* key, double lo, double hi,
                       long long (*get)(const RunConfig&), void (*set)(RunConfig&, long long),
                       const char* doc) {
      ConfigKey e{sec, key, KeyType::Integer, "", lo, hi, doc};
      e.get_int = get;
      e.set_int = set;
      k.push_back(e);
    };
    // The key of each plugin kind in section `sec`, in the table's order; its
    // params are the plugin's (torsim plugins).
    auto plugins = [&](const char* sec) {
      for (const PluginKindInfo& i : kPluginKinds) {
        if (std::string(i.section) != sec) continue;
        ConfigKey e{i.section, i.name, KeyType::Plugin, "", 0, 0, i.summary};
        e.kind = i.kind;
        e.choices = i.default_plugin;
        k.push_back(e);
      }
    };

    // hand (Table I)
    reals("hand", "link_lengths", 3, "m", 1e-6, 10, TORSIM_REALS(c.hand.link_length),
          "l_i1, l_i2, l_i3");
    reals("hand", "link_masses", 3, "kg", 1e-9, 1e3, TORSIM_REALS(c.hand.link_mass),
          "m_i1, m_i2, m_i3");
    real("hand", "fingertip_radius", "m", 1e-6, 1, TORSIM_REAL(c.hand.tip_radius), "r_i");
    custom("hand", "bases", "[[real; 3]; 2]", "m", "[[0, 0, 0], [0.1, 0, 0]]",
           +[](RunConfig& c, MapReader& m, const ReadContext&) {
             read_vec3_pair(m, "bases", c.hand.base, "expected a list of two [x, y, z] positions");
           },
           +[](YAML::Emitter& e, const RunConfig& c) { write_vec3_pair(e, "bases", c.hand.base); },
           "b_1, b_2: the finger bases, each in [-10, 10]");
    // object
    real("object", "mass", "kg", 1e-9, 1e3, TORSIM_REAL(c.hand.object_mass), "the cube's mass");
    real("object", "size", "m", 1e-6, 10, TORSIM_REAL(c.hand.object_size), "the cube's edge");
    real("object", "gravity", "m/s^2", 0, 100, TORSIM_REAL(c.hand.gravity),
         "acts on the object only");
    // scenario (MODEL.md §6-7)
    reals("scenario", "object_position", 3, "m", -INFINITY, INFINITY,
          TORSIM_REALS(c.object_position), "x(0), the object at rest, R = I");
    word("scenario", "initial", "ik|joints", +[](RunConfig& c) { return &c.initial; },
         "ik: the tips placed by inverse kinematics at the initial penetration; joints: as given");
    custom("scenario", "joints", "[[real; 3]; 2]", "rad", "[[2.13, -1.64, 0], [1.01, 1.64, 0]]",
           +[](RunConfig& c, MapReader& m, const ReadContext&) {
             read_vec3_pair(m, "joints", c.joints, "expected two lists [q_i1, q_i2, q_i3]");
           },
           +[](YAML::Emitter& e, const RunConfig& c) { write_vec3_pair(e, "joints", c.joints); },
           "q_1, q_2 (Table I): the elbow branch and q_i3(0) for ik, each in [-10, 10]");
    custom("scenario", "approach_angle", "[real; 2]", "rad", "unset",
           +[](RunConfig& c, MapReader& m, const ReadContext&) {
             if (m.has("approach_angle"))
               c.approach_angle = m.reals<2>("approach_angle", {0, 0}, -1.5, 1.5);
           },
           +[](YAML::Emitter& e, const RunConfig& c) {
             if (!c.approach_angle) return;
             e << YAML::Key << "approach_angle" << YAML::Value;
             emit_vec(e, c.approach_angle->data(), 2);
           },
           "beta_1, beta_2 in [-1.5, 1.5] (MODEL.md §7): the bases move along x so that each "
           "torsion axis makes beta_i with its face's inward normal");
    real("scenario", "initial_noise", "rad", 0, 1, TORSIM_REAL(c.initial_noise),
         "std. dev. of a random offset of q_i3(0) (from seed)");
    custom("scenario", "initial_penetration", "real or equilibrium", "m", "equilibrium",
           +[](RunConfig& c, MapReader& s, const ReadContext&) {
             if (const YAML::Node* p = s.take("initial_penetration")) {
               if (!(p->IsScalar() && p->Scalar() == "equilibrium")) {
                 const double v = s.to_real(*p, "initial_penetration");
                 s.check_range(*p, "initial_penetration", v, -1, 1);
                 c.initial_penetration = v;
               }
             }
           },
           +[](YAML::Emitter& e, const RunConfig& c) {
             e << YAML::Key << "initial_penetration" << YAML::Value;
             if (c.initial_penetration)
               e << *c.initial_penetration;
             else
               e << "equilibrium";
           },
           "Delta r_i(0) in [-1, 1], or equilibrium: sqrt(f_d / k_f) for the grasp force");
    // task
    real("task", "grasp_force", "N", 0, 1e4, TORSIM_REAL(c.grasp_force), "f_d");
    custom("task", "schedule", "list of {t, position_offset, attitude, torsion, grasp_force, ramp, shape}",
           "s, m, rad, rad, N, s", "[]", read_schedule, write_schedule,
           "setpoint changes at increasing t; a ramp (> 0) blends linearly or min-jerk");
    // contact
    plugins("contact");  // contact.normal, contact.torsion, ... (plugin_kinds.hpp)
    custom("contact", "friction", "{mu, patch}", "1", "{mu: 1, patch: hertz}",
           +[](RunConfig& c, MapReader& k, const ReadContext&) {
             MapReader f = k.map("friction");
             if (const YAML::Node* mu = f.take("mu")) {
               const double v = f.to_real(*mu, "mu");
               if (!(v > 0) || v > 1e6)
                 f.fail_key("mu", "the friction coefficient must be in (0, 1e6], got " + mu->Scalar());
               c.hand.friction_mu = v;
             }
             c.friction_patch = f.word("patch", c.friction_patch, {"hertz", "uniform"});
             c.hand.friction_c =
                 c.friction_patch == "hertz" ? 3 * 3.14159265358979323846 / 16 : 2.0 / 3.0;
             f.finish();
           },
           +[](YAML::Emitter& e, const RunConfig& c) {
             e << YAML::Key << "friction" << YAML::Value << YAML::BeginMap << YAML::Key << "mu"
               << YAML::Value << c.hand.friction_mu << YAML::Key << "patch" << YAML::Value
               << c.friction_patch << YAML::EndMap;
           },
           "mu in (0, 1e6] and the patch's pressure (hertz: c = 3 pi/16, uniform: 2/3) of the "
           "limit surface, for the friction demand and the tangential models");
    real("contact", "stabilization", "1/s", 0, 1e9, TORSIM_REAL(c.hand.gamma),
         "gamma: d/dt(A v) = -gamma A v");
    // models, run
    plugins("");  // controller, integrator (plugin_kinds.hpp)
    real("", "t_end", "s", 0, 1e7, TORSIM_REAL(c.t_end),
         "the simulated time (0: the record is the initial sample alone)");
    integer("", "max_steps", 1, 1e12, +[](const RunConfig& c) -> long long { return c.max_steps; },
            +[](RunConfig& c, long long v) { c.max_steps = static_cast<long>(v); },
            "a run taking more integrator steps is stopped as diverged");
    integer("", "seed", 0, 9007199254740992.0,
            +[](const RunConfig& c) -> long long { return static_cast<long long>(c.seed); },
            +[](RunConfig& c, long long v) { c.seed = static_cast<std::uint64_t>(v); },
            "the seed of every random choice of the run");
    // output
    custom("output", "dt", "real", "s", "0.001",
           +[](RunConfig& c, MapReader& o, const ReadContext&) {
             c.output_dt = o.real("dt", c.output_dt, 1e-9, 1e6);
             if (c.t_end / c.output_dt > kMaxSamples) {
               std::ostringstream m;
               m << "t_end / dt = " << c.t_end / c.output_dt << " output samples, more than "
                 << kMaxSamples << ": a larger dt (or a shorter t_end)";
               o.fail_key("dt", m.str());
             }
           },
           +[](YAML::Emitter& e, const RunConfig& c) {
             e << YAML::Key << "dt" << YAML::Value << c.output_dt;
           },
           "the output grid, in [1e-9, 1e6] and at most 1e8 samples");
    custom("output", "variables", "list of names", "", "all (a run), standard (a study)",
           read_variables,
           +[](YAML::Emitter& e, const RunConfig& c) {
             if (c.output.variables)
               e << YAML::Key << "variables" << YAML::Value << YAML::Flow << *c.output.variables;
           },
           "what a file records: variable names, all or standard (docs/file-format.md)");
    custom("output", "precision", "double|single", "", "double (a run), single (a study)",
           +[](RunConfig& c, MapReader& o, const ReadContext&) {
             if (o.has("precision"))
               c.output.single = o.word("precision", "double", {"double", "single"}) == "single";
           },
           +[](YAML::Emitter& e, const RunConfig& c) {
             if (c.output.single)
               e << YAML::Key << "precision" << YAML::Value << (*c.output.single ? "single" : "double");
           },
           "the time series' floating-point type");
    custom("output", "compression", "integer", "", "0 (a run), 1 (a study)",
           +[](RunConfig& c, MapReader& o, const ReadContext&) {
             if (const YAML::Node* z = o.take("compression")) {
               const double v = o.to_real(*z, "compression");
               if (v != std::floor(v) || v < 0 || v > 9)
                 o.fail_key("compression", "a deflate level, an integer 0..9 (0: none)");
               c.output.compression = static_cast<int>(v);
             }
           },
           +[](YAML::Emitter& e, const RunConfig& c) {
             if (c.output.compression)
               e << YAML::Key << "compression" << YAML::Value << *c.output.compression;
           },
           "deflate level 0..9 (with shuffle), 0: none");
    custom("output", "series", "bool", "", "true",
           +[](RunConfig& c, MapReader& o, const ReadContext&) {
             if (const YAML::Node* sr = o.take("series")) {
               try {
                 c.output.series = sr->as<bool>();
               } catch (const YAML::Exception&) {
                 o.fail_key("series", "expected true or false");
               }
             }
           },
           +[](YAML::Emitter& e, const RunConfig& c) {
             if (!c.output.series) e << YAML::Key << "series" << YAML::Value << false;
           },
           "false: per-run summaries only (studies)");
    custom("", "plugin_path", "list of folders", "", "[]",
           +[](RunConfig&, MapReader& t, const ReadContext&) { t.allow({"plugin_path"}); },
           +[](YAML::Emitter& e, const RunConfig& c) {
             e << YAML::Key << "plugin_path" << YAML::Value << YAML::Flow << c.plugin_path;
           },
           "more plugin folders, relative to the root config's folder");
    return k;
  }();
  return keys;
}
#undef TORSIM_REAL
#undef TORSIM_REALS

void read_key(const ConfigKey& k, RunConfig& c, MapReader& m, const ReadContext& ctx) {
  switch (k.type) {
    case KeyType::Real: {
      double* v = k.reals(c);
      *v = m.real(k.key, *v, k.lo, k.hi);
      break;
    }
    case KeyType::Integer:
      k.set_int(c, m.integer(k.key, k.get_int(c), static_cast<long long>(k.lo),
                             static_cast<long long>(k.hi)));
      break;
    case KeyType::Reals: {
      double* v = k.reals(c);
      if (k.n == 3) {
        const auto a = m.reals<3>(k.key, {v[0], v[1], v[2]}, k.lo, k.hi);
        std::copy(a.begin(), a.end(), v);
      } else {
        const auto a = m.reals<2>(k.key, {v[0], v[1]}, k.lo, k.hi);
        std::copy(a.begin(), a.end(), v);
      }
      break;
    }
    case KeyType::Word: {
      std::string* w = k.word(c);
      *w = m.word(k.key, *w, split_choices(k.choices));
      break;
    }
    case KeyType::Plugin: {
      const bool given = m.has(k.key);
      c.plugin(k.kind) = read_plugin(m, k.key, k.kind, k.choices, ctx.reg);
      if (k.kind == PluginKind::Tangential && given)
        check_combination(c, ctx.reg, MapReader(m.node()[k.key], m.full(k.key), ctx.src));
      break;
    }
    case KeyType::Custom:
      k.read(c, m, ctx);
      break;
  }
}

void write_key(YAML::Emitter& e, const ConfigKey& k, const RunConfig& c) {
  RunConfig& mc = const_cast<RunConfig&>(c);  // the accessors only read here
  switch (k.type) {
    case KeyType::Real:
      e << YAML::Key << k.key << YAML::Value << *k.reals(mc);
      break;
    case KeyType::Integer:
      e << YAML::Key << k.key << YAML::Value << k.get_int(c);
      break;
    case KeyType::Reals:
      e << YAML::Key << k.key << YAML::Value;
      emit_vec(e, k.reals(mc), k.n);
      break;
    case KeyType::Word:
      e << YAML::Key << k.key << YAML::Value << *k.word(mc);
      break;
    case KeyType::Plugin:
      emit_plugin(e, k.key, mc.plugin(k.kind));
      break;
    case KeyType::Custom:
      k.write(e, c);
      break;
  }
}

RunConfig build(const YAML::Node& root, const std::string& name, const Registry& reg,
                const std::shared_ptr<const detail::Source>& src) {
  RunConfig c;
  c.source = name;
  MapReader top(root, "", src);
  c.plugin_path = plugin_dirs(root, name);
  const ReadContext ctx{reg, src};
  // Sections are contiguous in the schema: each is read, then checked for
  // unknown keys, before the next one.
  std::string open;
  std::optional<MapReader> section;
  for (const ConfigKey& k : config_schema()) {
    if (*k.section == '\0') {
      if (section) section->finish();
      section.reset();
      open.clear();
      read_key(k, c, top, ctx);
      continue;
    }
    if (!section || open != k.section) {
      if (section) section->finish();
      section.emplace(top.map(k.section));
      open = k.section;
    }
    read_key(k, c, *section, ctx);
  }
  if (section) section->finish();
  top.finish();
  return c;
}

}  // namespace

PluginChoice& RunConfig::plugin(PluginKind k) {
  switch (k) {
#define TORSIM_DETAIL_KIND_CASE(E, name, section, def, summary) \
  case PluginKind::E:                                         \
    return name;
    TORSIM_PLUGIN_KINDS(TORSIM_DETAIL_KIND_CASE)
#undef TORSIM_DETAIL_KIND_CASE
  }
  throw Error(std::string("no plugin kind ") + std::to_string(index_of(k)));
}
const PluginChoice& RunConfig::plugin(PluginKind k) const {
  return const_cast<RunConfig*>(this)->plugin(k);
}

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set '" + text + "': expected key.path=value");
  return {text.substr(0, eq), text.substr(eq + 1), ""};
}

RunConfig load_config_text(const std::string& text, const std::string& name,
                           const std::vector<Override>& overrides, const Registry& registry) {
  // A key set on the command line (or by a derived config or a study axis)
  // has no line in this file: its messages name where it came from.
  auto src = std::make_shared<detail::Source>();
  src->file = name;
  for (const Override& o : overrides)
    src->origins.emplace_back(
        o.path, o.origin.empty() ? name + " (--set " + o.path + "=" + o.value + ")" : o.origin);
  return build(parse(text, name, overrides), name, registry, src);
}

namespace {

/// Resolves `base:`/`set:` derivation: the text of the root config and the
/// overrides (the derived files' `set` entries first, then `extra`).
std::pair<std::string, std::string> resolve_base_text(const std::string& text,
                                                      const std::string& file,
                                                      std::vector<Override>& overrides,
                                                      std::vector<std::string> chain);
std::pair<std::string, std::string> resolve_base(const std::string& file,
                                                 std::vector<Override>& overrides,
                                                 std::vector<std::string> chain = {}) {
  return resolve_base_text(read_file(file), file, overrides, std::move(chain));
}

/// `text` as the contents of `file` (a relative base: is relative to its folder).
std::pair<std::string, std::string> resolve_base_text(const std::string& text,
                                                      const std::string& file,
                                                      std::vector<Override>& overrides,
                                                      std::vector<std::string> chain) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return {text, file};  // parse() reports the syntax error
  }
  if (!root.IsMap() || !root["base"]) return {text, file};
  // The non-throwing overloads: a name the OS refuses (too long, say) is no file.
  std::error_code fs_ec;
  if (std::filesystem::is_regular_file(file, fs_ec)) {
    const std::filesystem::path c = std::filesystem::weakly_canonical(file, fs_ec);
    chain.push_back(fs_ec ? file : c.string());
  }
  MapReader m(root, "", file);
  const YAML::Node& b = m.require("base");
  if (!b.IsScalar()) m.fail(b, "base: expected a config file name");
  std::vector<Override> mine;
  if (const YAML::Node* set = m.take("set")) {
    MapReader s(*set, "set", file);
    for (auto it = set->begin(); it != set->end(); ++it) {
      const std::string key = it->first.Scalar();
      s.take(key);
      YAML::Emitter e;
      e << YAML::Flow << it->second;
      mine.push_back({key, e.c_str(), where(file, it->first)});
    }
  }
  m.finish();
  std::filesystem::path base(b.Scalar());
  if (base.is_relative()) base = std::filesystem::path(file).parent_path() / base;
  const std::string next = base.lexically_normal().string();
  // Errors of the base name the line that names it.
  if (!std::filesystem::is_regular_file(next, fs_ec))
    throw ConfigError(where(file, b) + ": base: no config file " + next);
  const std::filesystem::path canon_path = std::filesystem::weakly_canonical(next, fs_ec);
  const std::string canon = fs_ec ? next : canon_path.string();
  if (std::find(chain.begin(), chain.end(), canon) != chain.end()) {
    std::string cycle;
    for (const std::string& c : chain) cycle += std::filesystem::path(c).filename().string() + " -> ";
    throw ConfigError(where(file, b) + ": base: the configs derive from each other in a cycle (" +
                      cycle + std::filesystem::path(canon).filename().string() + ")");
  }
  auto r = resolve_base(next, overrides, chain);
  overrides.insert(overrides.end(), mine.begin(), mine.end());
  return r;
}

}  // namespace

ConfigFile resolve_config_file(const std::string& file) {
  ConfigFile f;
  f.file = file;
  std::tie(f.root_text, f.root_file) = resolve_base(file, f.overrides);
  return f;
}

RunConfig load_config(const ConfigFile& file, const std::vector<Override>& overrides,
                      const Registry& registry) {
  std::vector<Override> all;
  all.reserve(file.overrides.size() + overrides.size());
  all.insert(all.end(), file.overrides.begin(), file.overrides.end());
  all.insert(all.end(), overrides.begin(), overrides.end());
  RunConfig c = load_config_text(file.root_text, file.root_file, all, registry);
  c.source = file.file;
  return c;
}

RunConfig load_config(const std::string& file, const std::vector<Override>& overrides,
                      const Registry& registry) {
  return load_config(resolve_config_file(file), overrides, registry);
}

RunConfig load_config_yaml(const std::string& text, const std::string& name,
                           const std::vector<Override>& overrides, const Registry& registry) {
  std::vector<Override> all;
  const auto [root_text, root_file] = resolve_base_text(text, name, all, {});
  all.insert(all.end(), overrides.begin(), overrides.end());
  RunConfig c = load_config_text(root_text, root_file, all, registry);
  c.source = name;
  return c;
}

std::vector<std::string> config_yaml_plugin_path(const std::string& text, const std::string& name,
                                                 const std::vector<Override>& overrides) {
  std::vector<Override> all;
  const auto [root_text, root_file] = resolve_base_text(text, name, all, {});
  all.insert(all.end(), overrides.begin(), overrides.end());
  return plugin_dirs(parse(root_text, root_file, all), root_file);
}

std::vector<std::string> config_plugin_path(const std::string& file,
                                            const std::vector<Override>& overrides) {
  std::vector<Override> all;
  const auto [text, root_file] = resolve_base(file, all);
  all.insert(all.end(), overrides.begin(), overrides.end());
  return plugin_dirs(parse(text, root_file, all), root_file);
}

std::string config_reference_markdown() {
  auto num = [](double v) {
    if (std::isinf(v)) return std::string(v < 0 ? "-inf" : "inf");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  std::string out =
      "| key | type | unit | valid | default | meaning |\n|---|---|---|---|---|---|\n";
  RunConfig d;
  for (const ConfigKey& k : config_schema()) {
    std::string type, valid, def;
    switch (k.type) {
      case KeyType::Real:
        type = "real";
        valid = "[" + num(k.lo) + ", " + num(k.hi) + "]";
        def = num(*k.reals(d));
        break;
      case KeyType::Integer:
        type = "integer";
        valid = "[" + num(k.lo) + ", " + num(k.hi) + "]";
        def = std::to_string(k.get_int(d));
        break;
      case KeyType::Reals: {
        type = "[real; " + std::to_string(k.n) + "]";
        valid = std::isinf(k.lo) ? "" : "each in [" + num(k.lo) + ", " + num(k.hi) + "]";
        const double* v = k.reals(d);
        def = "[";
        for (int i = 0; i < k.n; ++i) def += (i ? ", " : "") + num(v[i]);
        def += "]";
        break;
      }
      case KeyType::Word: {
        type = "word";
        for (const std::string& w : split_choices(k.choices)) valid += (valid.empty() ? "" : ", ") + w;
        def = *k.word(d);
        break;
      }
      case KeyType::Plugin:
        type = "{plugin, params}";
        valid = std::string(to_string(k.kind)) + " plugin";
        def = k.choices;
        break;
      case KeyType::Custom:
        type = k.type_doc;
        def = k.default_doc;
        break;
    }
    const std::string path = *k.section ? std::string(k.section) + "." + k.key : k.key;
    std::string doc = k.doc;
    for (std::size_t at = 0; (at = doc.find('|', at)) != std::string::npos; at += 2) doc.replace(at, 1, "\\|");
    for (std::size_t at = 0; (at = type.find('|', at)) != std::string::npos; at += 2) type.replace(at, 1, "\\|");
    out += "| `" + path + "` | " + type + " | " + k.unit + " | " + valid + " | " + def + " | " + doc + " |\n";
  }
  return out;
}

std::string to_yaml(const RunConfig& c) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  std::string open;
  for (const ConfigKey& k : config_schema()) {
    if (open != k.section) {
      if (!open.empty()) e << YAML::EndMap;
      open = k.section;
      if (!open.empty()) e << YAML::Key << open << YAML::Value << YAML::BeginMap;
    }
    write_key(e, k, c);
  }
  if (!open.empty()) e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace torsim
