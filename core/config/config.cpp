#include "torsim/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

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

RunConfig build(const YAML::Node& root, const std::string& name, const Registry& reg,
                const std::shared_ptr<const detail::Source>& src) {
  RunConfig c;
  c.source = name;
  MapReader top(root, "", src);
  top.allow({"plugin_path"});
  c.plugin_path = plugin_dirs(root, name);

  {
    MapReader h = top.map("hand");
    c.hand.link_length = h.reals<3>("link_lengths", c.hand.link_length, 1e-6, 10);
    c.hand.link_mass = h.reals<3>("link_masses", c.hand.link_mass, 1e-9, 1e3);
    c.hand.tip_radius = h.real("fingertip_radius", c.hand.tip_radius, 1e-6, 1);
    if (const YAML::Node* b = h.take("bases")) {
      if (!b->IsSequence() || b->size() != 2)
        h.fail(*b, "bases: expected a list of two [x, y, z] positions");
      for (int i = 0; i < 2; ++i) {
        auto a = h.reals_of<3>((*b)[i], "bases[" + std::to_string(i) + "]", -10, 10);
        c.hand.base[i] = Vec3(a[0], a[1], a[2]);
      }
    }
    h.finish();
  }
  {
    MapReader o = top.map("object");
    c.hand.object_mass = o.real("mass", c.hand.object_mass, 1e-9, 1e3);
    c.hand.object_size = o.real("size", c.hand.object_size, 1e-6, 10);
    c.hand.gravity = o.real("gravity", c.hand.gravity, 0, 100);
    o.finish();
  }
  {
    MapReader s = top.map("scenario");
    c.object_position = s.vec3("object_position", c.object_position);
    if (s.has("approach_angle")) c.approach_angle = s.reals<2>("approach_angle", {0, 0}, -1.5, 1.5);
    c.initial_noise = s.real("initial_noise", 0, 0, 1);
    c.initial = s.word("initial", c.initial, {"ik", "joints"});
    if (const YAML::Node* j = s.take("joints")) {
      if (!j->IsSequence() || j->size() != 2)
        s.fail(*j, "joints: expected two lists [q_i1, q_i2, q_i3]");
      for (int i = 0; i < 2; ++i) {
        auto a = s.reals_of<3>((*j)[i], "joints[" + std::to_string(i) + "]", -10, 10);
        c.joints[i] = Vec3(a[0], a[1], a[2]);
      }
    }
    if (const YAML::Node* p = s.take("initial_penetration")) {
      if (!(p->IsScalar() && p->Scalar() == "equilibrium")) {
        const double v = s.to_real(*p, "initial_penetration");
        s.check_range(*p, "initial_penetration", v, -1, 1);
        c.initial_penetration = v;
      }
    }
    s.finish();
  }
  {
    MapReader t = top.map("task");
    c.grasp_force = t.real("grasp_force", c.grasp_force, 0, 1e4);
    if (const YAML::Node* sch = t.take("schedule")) {
      if (!sch->IsSequence()) t.fail(*sch, "schedule: expected a list of setpoint changes");
      double last = -1;
      for (std::size_t i = 0; i < sch->size(); ++i) {
        MapReader e((*sch)[i], t.full("schedule." + std::to_string(i)), src);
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
        s.shape = e.word("shape", "linear", {"linear", "min-jerk"}) == "min-jerk"
                      ? RampShape::MinJerk
                      : RampShape::Linear;
        e.finish();
        if (!c.schedule.empty() && c.schedule.back().t + c.schedule.back().ramp > s.t)
          e.fail(tn, "t: starts before the previous entry's ramp ends (at " +
                         std::to_string(c.schedule.back().t + c.schedule.back().ramp) + " s)");
        c.schedule.push_back(s);
      }
    }
    t.finish();
  }
  {
    MapReader k = top.map("contact");
    c.normal = read_plugin(k, "normal", PluginKind::Normal, "lumped-quadratic", reg);
    c.torsion = read_plugin(k, "torsion", PluginKind::Torsion, "paper", reg);
    const bool tangential_given = k.has("tangential");
    c.tangential = read_plugin(k, "tangential", PluginKind::Tangential, "rolling", reg);
    if (tangential_given)
      check_combination(c, reg, MapReader(k.node()["tangential"], k.full("tangential"), src));
    {
      MapReader f = k.map("friction");
      if (const YAML::Node* mu = f.take("mu")) {
        const double v = f.to_real(*mu, "mu");
        if (!(v > 0) || v > 1e6) f.fail_key("mu", "the friction coefficient must be in (0, 1e6], got " + mu->Scalar());
        c.hand.friction_mu = v;
      }
      c.friction_patch = f.word("patch", c.friction_patch, {"hertz", "uniform"});
      c.hand.friction_c = c.friction_patch == "hertz" ? 3 * 3.14159265358979323846 / 16 : 2.0 / 3.0;
      f.finish();
    }
    c.hand.gamma = k.real("stabilization", c.hand.gamma, 0, 1e9);
    k.finish();
  }
  c.controller = read_plugin(top, "controller", PluginKind::Controller, "paper", reg);
  c.integrator = read_plugin(top, "integrator", PluginKind::Integrator, "dopri5", reg);
  c.t_end = top.real("t_end", c.t_end, 0, 1e7);
  c.seed = static_cast<std::uint64_t>(top.integer("seed", 1, 0, 9007199254740992LL));
  c.max_steps = static_cast<long>(top.integer("max_steps", c.max_steps, 1, 1000000000000LL));
  {
    MapReader o = top.map("output");
    c.output_dt = o.real("dt", c.output_dt, 1e-9, 1e6);
    if (c.t_end / c.output_dt > kMaxSamples) {
      std::ostringstream m;
      m << "t_end / dt = " << c.t_end / c.output_dt << " output samples, more than " << kMaxSamples
        << ": a larger dt (or a shorter t_end)";
      o.fail_key("dt", m.str());
    }
    if (const YAML::Node* v = o.take("variables")) {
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
          o.fail_key("variables", "'" + name + "' is not a variable (all, standard, or: " +
                                      join(known) + ")");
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
    if (o.has("precision")) c.output.single = o.word("precision", "double", {"double", "single"}) == "single";
    if (const YAML::Node* z = o.take("compression")) {
      const double v = o.to_real(*z, "compression");
      if (v != std::floor(v) || v < 0 || v > 9)
        o.fail_key("compression", "a deflate level, an integer 0..9 (0: none)");
      c.output.compression = static_cast<int>(v);
    }
    if (const YAML::Node* sr = o.take("series")) {
      try {
        c.output.series = sr->as<bool>();
      } catch (const YAML::Exception&) {
        o.fail_key("series", "expected true or false");
      }
    }
    o.finish();
  }
  top.finish();
  return c;
}

}  // namespace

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

RunConfig load_config(const std::string& file, const std::vector<Override>& overrides,
                      const Registry& registry) {
  std::vector<Override> all;
  const auto [text, root_file] = resolve_base(file, all);
  all.insert(all.end(), overrides.begin(), overrides.end());
  RunConfig c = load_config_text(text, root_file, all, registry);
  c.source = file;
  return c;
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

namespace {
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
}  // namespace

std::string to_yaml(const RunConfig& c) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  e << YAML::Key << "hand" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "link_lengths" << YAML::Value;
  emit_vec(e, c.hand.link_length.data(), 3);
  e << YAML::Key << "link_masses" << YAML::Value;
  emit_vec(e, c.hand.link_mass.data(), 3);
  e << YAML::Key << "fingertip_radius" << YAML::Value << c.hand.tip_radius;
  e << YAML::Key << "bases" << YAML::Value << YAML::BeginSeq;
  for (const Vec3& b : c.hand.base) emit_vec(e, b.data(), 3);
  e << YAML::EndSeq << YAML::EndMap;
  e << YAML::Key << "object" << YAML::Value << YAML::BeginMap << YAML::Key << "mass" << YAML::Value
    << c.hand.object_mass << YAML::Key << "size" << YAML::Value << c.hand.object_size << YAML::Key
    << "gravity" << YAML::Value << c.hand.gravity << YAML::EndMap;
  e << YAML::Key << "scenario" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "object_position" << YAML::Value;
  emit_vec(e, c.object_position.data(), 3);
  e << YAML::Key << "initial" << YAML::Value << c.initial;
  e << YAML::Key << "joints" << YAML::Value << YAML::BeginSeq;
  for (const Vec3& q : c.joints) emit_vec(e, q.data(), 3);
  e << YAML::EndSeq;
  if (c.approach_angle) {
    e << YAML::Key << "approach_angle" << YAML::Value;
    emit_vec(e, c.approach_angle->data(), 2);
  }
  e << YAML::Key << "initial_noise" << YAML::Value << c.initial_noise;
  e << YAML::Key << "initial_penetration" << YAML::Value;
  if (c.initial_penetration)
    e << *c.initial_penetration;
  else
    e << "equilibrium";
  e << YAML::EndMap;
  e << YAML::Key << "task" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "grasp_force" << YAML::Value << c.grasp_force;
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
  e << YAML::EndSeq << YAML::EndMap;
  e << YAML::Key << "contact" << YAML::Value << YAML::BeginMap;
  emit_plugin(e, "normal", c.normal);
  emit_plugin(e, "torsion", c.torsion);
  emit_plugin(e, "tangential", c.tangential);
  e << YAML::Key << "friction" << YAML::Value << YAML::BeginMap << YAML::Key << "mu"
    << YAML::Value << c.hand.friction_mu << YAML::Key << "patch" << YAML::Value
    << c.friction_patch << YAML::EndMap;
  e << YAML::Key << "stabilization" << YAML::Value << c.hand.gamma << YAML::EndMap;
  emit_plugin(e, "controller", c.controller);
  emit_plugin(e, "integrator", c.integrator);
  e << YAML::Key << "t_end" << YAML::Value << c.t_end;
  e << YAML::Key << "max_steps" << YAML::Value << c.max_steps;
  e << YAML::Key << "seed" << YAML::Value << c.seed;
  e << YAML::Key << "output" << YAML::Value << YAML::BeginMap << YAML::Key << "dt" << YAML::Value
    << c.output_dt;
  if (c.output.variables)
    e << YAML::Key << "variables" << YAML::Value << YAML::Flow << *c.output.variables;
  if (c.output.single)
    e << YAML::Key << "precision" << YAML::Value << (*c.output.single ? "single" : "double");
  if (c.output.compression) e << YAML::Key << "compression" << YAML::Value << *c.output.compression;
  if (!c.output.series) e << YAML::Key << "series" << YAML::Value << false;
  e << YAML::EndMap;
  e << YAML::Key << "plugin_path" << YAML::Value << YAML::Flow << c.plugin_path;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace torsim
