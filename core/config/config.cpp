#include "torsim/config.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <functional>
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

std::string read_file(const std::string& file) { return read_input_file(file, "config"); }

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
    const std::string dir = (p.is_absolute() ? p : base / p).lexically_normal().string();
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
      throw ConfigError(where(file, d) + ": plugin_path: no folder " + dir +
                        (p.is_absolute() ? std::string()
                                         : " (a relative folder is taken from the root config's "
                                           "folder, " + (base.empty() ? std::string(".") : base.string()) + ")"));
    dirs.push_back(dir);
  }
  return dirs;
}

// ---------------------------------------------------------------------------
// The config schema: every key of a run config, declared once with its type.
// build() reads the keys in this order, to_yaml() writes them in it (the
// resolved config of every file), config_reference_markdown() documents them.
// Every key is made by a maker of its type (real, integer, reals, word,
// boolean, plugin, optional ..., a mapping or a list of declared fields), which
// derives its reading, its writing and its documentation (type, valid values,
// default) from what is declared: no key has a reader or a doc of its own.

void emit_vec(YAML::Emitter& e, const double* v, int n) {
  e << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < n; ++i) e << v[i];
  e << YAML::EndSeq;
}
void emit_plugin(YAML::Emitter& e, const std::string& key, const PluginChoice& p) {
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

std::string num(double v) {
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
std::string interval(double lo, double hi, bool lo_open = false) {
  return (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + "]";
}
std::string list_text(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}
std::vector<std::string> split_choices(const std::string& c) {
  std::vector<std::string> v;
  std::stringstream ss(c);
  for (std::string w; std::getline(ss, w, '|');) v.push_back(w);
  return v;
}

/// One declared key of a mapping of objects Obj (RunConfig for the config's
/// keys, ScheduleEntry for a schedule entry's): its documentation, derived by
/// its maker, and how it is read and written.
template <class Obj>
struct Field {
  std::string key, type, unit, valid, def, doc;
  std::function<void(Obj&, MapReader&, const ReadContext&)> read = {};  ///< default kept when absent
  std::function<void(YAML::Emitter&, const Obj&)> write = {};           ///< nothing when unset
  std::vector<Field<Obj>> sub = {};  ///< a mapping of fields (contact.friction): its fields, for the docs
  std::vector<Field<ScheduleEntry>> entry = {};  ///< a list of entries: the entry's fields, for the docs
};

/// Makers, one per type. `acc` gives the member a key reads and writes.
template <class Obj>
struct Makers {
  using F = Field<Obj>;
  static F real(const char* key, const char* unit, double lo, double hi,
                std::function<double&(Obj&)> acc, const char* doc, bool lo_open = false,
                std::function<void(const Obj&, MapReader&)> check = {}) {
    F f{key, "real", unit, interval(lo, hi, lo_open), "", doc};
    Obj d{};
    f.def = num(acc(d));
    f.read = [=](Obj& o, MapReader& m, const ReadContext&) {
      double& v = acc(o);
      if (lo_open) {
        if (const YAML::Node* n = m.take(key)) {
          const double x = m.to_real(*n, key);
          if (!(x > lo) || x > hi)
            m.fail_key(key, "value " + num(x) + " is out of range " + interval(lo, hi, true));
          v = x;
        }
      } else {
        v = m.real(key, v, lo, hi);
      }
      if (check) check(o, m);
    };
    f.write = [=](YAML::Emitter& e, const Obj& o) {
      e << YAML::Key << key << YAML::Value << acc(const_cast<Obj&>(o));
    };
    return f;
  }
  static F integer(const char* key, double lo, double hi, std::function<long long(const Obj&)> get,
                   std::function<void(Obj&, long long)> set, const char* doc) {
    F f{key, "integer", "", interval(lo, hi), "", doc};
    f.def = std::to_string(get(Obj{}));
    f.read = [=](Obj& o, MapReader& m, const ReadContext&) {
      set(o, m.integer(key, get(o), static_cast<long long>(lo), static_cast<long long>(hi)));
    };
    f.write = [=](YAML::Emitter& e, const Obj& o) { e << YAML::Key << key << YAML::Value << get(o); };
    return f;
  }
  template <int N>
  static F reals(const char* key, const char* unit, double lo, double hi,
                 std::function<double*(Obj&)> acc, const char* doc) {
    F f{key, "[real; " + std::to_string(N) + "]", unit,
        std::isinf(lo) ? std::string() : "each in " + interval(lo, hi), "", doc};
    Obj d{};
    f.def = list_text(acc(d), N);
    f.read = [=](Obj& o, MapReader& m, const ReadContext&) {
      double* v = acc(o);
      std::array<double, N> def;
      std::copy(v, v + N, def.begin());
      const auto a = m.reals<N>(key, def, lo, hi);
      std::copy(a.begin(), a.end(), v);
    };
    f.write = [=](YAML::Emitter& e, const Obj& o) {
      e << YAML::Key << key << YAML::Value;
      emit_vec(e, acc(const_cast<Obj&>(o)), N);
    };
    return f;
  }
  /// Two 3-vectors, one per finger ([[x, y, z], [x, y, z]]).
  static F vec3_pair(const char* key, const char* unit, double lo, double hi,
                     std::function<std::array<Vec3, 2>&(Obj&)> acc, const char* doc) {
    F f{key, "[[real; 3]; 2]", unit, "each in " + interval(lo, hi), "", doc};
    Obj d{};
    const std::array<Vec3, 2>& v0 = acc(d);
    f.def = "[" + list_text(v0[0].data(), 3) + ", " + list_text(v0[1].data(), 3) + "]";
    f.read = [=](Obj& o, MapReader& m, const ReadContext&) {
      const YAML::Node* b = m.take(key);
      if (!b) return;
      if (!b->IsSequence() || b->size() != static_cast<std::size_t>(kFingers))
        m.fail(*b, std::string(key) + ": expected a list of two [x, y, z], one per finger");
      for (int i = 0; i < kFingers; ++i) {
        const auto a = m.reals_of<3>((*b)[i], std::string(key) + "[" + std::to_string(i) + "]", lo, hi);
        acc(o)[static_cast<std::size_t>(i)] = Vec3(a[0], a[1], a[2]);
      }
    };
    f.write = [=](YAML::Emitter& e, const Obj& o) {
      e << YAML::Key << key << YAML::Value << YAML::BeginSeq;
      for (const Vec3& b : acc(const_cast<Obj&>(o))) emit_vec(e, b.data(), 3);
      e << YAML::EndSeq;
    };
    return f;
  }
  /// N reals, or unset (not written).
  template <int N>
  static F optional_reals(const char* key, const char* unit, double lo, double hi,
                          std::function<std::optional<std::array<double, N>>&(Obj&)> acc,
                          const char* doc) {
    F f = reals_doc<N>(key, unit, lo, hi, doc);
    f.read = [=](Obj& o, MapReader& m, const ReadContext&) {
      if (m.has(key)) acc(o) = m.reals<N>(key, {}, lo, hi);
    };
    f.write = [=](YAML::Emitter& e, const Obj& o) {
      const auto& v = acc(const_cast<Obj&>(o));
      if (!v) return;
      e << YAML::Key << key << YAML::Value;
      emit_vec(e, v->data(), N);
    };
    return f;
  }
  template <int N>
  static F reals_doc(const char* key, const char* unit, double lo, double hi, const char* doc) {
    return F{key, "[real; " + std::to_string(N) + "]", unit, "each in " + interval(lo, hi), "unset",
             doc};
  }
  /// A real, or unset (not written).
  static F optional_real(const char* key, const char* unit, double lo, double hi,
                         std::function<std::optional<double>&(Obj&)> acc, const char* doc) {
    F f{key, "real", unit, interval(lo, hi), "unset", doc};
    f.read = [=](Obj& o, MapReader& m, const ReadContext&) {
      if (m.has(key)) acc(o) = m.real(key, 0, lo, hi);
    };
    f.write = [=](YAML::Emitter& e, const Obj& o) {
      if (const auto& v = acc(const_cast<Obj&>(o))) e << YAML::Key << key << YAML::Value << *v;
    };
    return f;
  }
  /// A real, or the word `word` (written as such) meaning unset.
  static F real_or_word(const char* key, const char* unit, double lo, double hi, const char* word,
                        std::function<std::optional<double>&(Obj&)> acc, const char* doc) {
    F f{key, "real or " + std::string(word), unit, interval(lo, hi) + " or " + word, word, doc};
    f.read = [=](Obj& o, MapReader& m, const ReadContext&) {
      const YAML::Node* n = m.take(key);
      if (!n || (n->IsScalar() && n->Scalar() == word)) return;
      const double v = m.to_real(*n, key);
      m.check_range(*n, key, v, lo, hi);
      acc(o) = v;
    };
    f.write = [=](YAML::Emitter& e, const Obj& o) {
      e << YAML::Key << key << YAML::Value;
      if (const auto& v = acc(const_cast<Obj&>(o)))
        e << *v;
      else
        e << word;
    };
    return f;
  }
  /// One of `choices` ("a|b"); `after` derives what follows from it.
  static F word(const char* key, const char* choices, std::function<std::string&(Obj&)> acc,
                const char* doc, std::function<void(Obj&)> after = {}) {
    F f{key, "word", "", "", "", doc};
    for (const std::string& w : split_choices(choices)) f.valid += (f.valid.empty() ? "" : ", ") + w;
    Obj d{};
    f.def = acc(d);
    f.read = [=](Obj& o, MapReader& m, const ReadContext&) {
      acc(o) = m.word(key, acc(o), split_choices(choices));
      if (after) after(o);
    };
    f.write = [=](YAML::Emitter& e, const Obj& o) {
      e << YAML::Key << key << YAML::Value << acc(const_cast<Obj&>(o));
    };
    return f;
  }
  /// One of two words, or unset (not written): false for the first, true for the second.
  static F optional_choice(const char* key, const char* first, const char* second,
                           std::function<std::optional<bool>&(Obj&)> acc, const char* def_doc,
                           const char* doc) {
    F f{key, "word", "", std::string(first) + ", " + second, def_doc, doc};
    f.read = [=](Obj& o, MapReader& m, const ReadContext&) {
      if (m.has(key)) acc(o) = m.word(key, first, {first, second}) == second;
    };
    f.write = [=](YAML::Emitter& e, const Obj& o) {
      if (const auto& v = acc(const_cast<Obj&>(o)))
        e << YAML::Key << key << YAML::Value << (*v ? second : first);
    };
    return f;
  }
  /// An integer, or unset (not written).
  static F optional_integer(const char* key, long long lo, long long hi,
                            std::function<std::optional<int>&(Obj&)> acc, const char* def_doc,
                            const char* doc) {
    F f{key, "integer", "", interval(static_cast<double>(lo), static_cast<double>(hi)), def_doc, doc};
    f.read = [=](Obj& o, MapReader& m, const ReadContext&) {
      if (m.has(key)) acc(o) = static_cast<int>(m.integer(key, lo, lo, hi));
    };
    f.write = [=](YAML::Emitter& e, const Obj& o) {
      if (const auto& v = acc(const_cast<Obj&>(o))) e << YAML::Key << key << YAML::Value << *v;
    };
    return f;
  }
  /// true or false; written only when it is not the default.
  static F boolean(const char* key, std::function<bool&(Obj&)> acc, const char* doc) {
    F f{key, "boolean", "", "true, false", "", doc};
    Obj d{};
    const bool def = acc(d);
    f.def = def ? "true" : "false";
    f.read = [=](Obj& o, MapReader& m, const ReadContext&) {
      if (const YAML::Node* n = m.take(key)) {
        try {
          if (!n->IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "");
          acc(o) = n->as<bool>();
        } catch (const YAML::Exception&) {
          m.fail_key(key, "expected true or false");
        }
      }
    };
    f.write = [=](YAML::Emitter& e, const Obj& o) {
      const bool v = acc(const_cast<Obj&>(o));
      if (v != def) e << YAML::Key << key << YAML::Value << v;
    };
    return f;
  }
};

using Key = Field<RunConfig>;
using M = Makers<RunConfig>;
using E = Makers<ScheduleEntry>;

/// A schedule entry's fields, declared once.
const std::vector<Field<ScheduleEntry>>& schedule_fields() {
  static const std::vector<Field<ScheduleEntry>> f = [] {
    std::vector<Field<ScheduleEntry>> v;
    v.push_back(E::real("t", "s", 0, 1e9, [](ScheduleEntry& s) -> double& { return s.t; },
                        "when the change starts (required; increasing)"));
    Field<ScheduleEntry> po = E::reals_doc<3>("position_offset", "m", -INFINITY, INFINITY,
                                              "x_d − x~(0): the object position setpoint");
    po.valid = "";
    po.read = [](ScheduleEntry& s, MapReader& m, const ReadContext&) {
      if (m.has("position_offset")) s.position_offset = m.vec3("position_offset", Vec3::Zero());
    };
    po.write = [](YAML::Emitter& e, const ScheduleEntry& s) {
      if (!s.position_offset) return;
      e << YAML::Key << "position_offset" << YAML::Value;
      emit_vec(e, s.position_offset->data(), 3);
    };
    v.push_back(po);
    v.push_back(E::optional_real("attitude", "rad", -10, 10,
                                 [](ScheduleEntry& s) -> std::optional<double>& { return s.attitude; },
                                 "theta_d: the object attitude setpoint"));
    v.push_back(E::optional_reals<2>(
        "torsion", "rad", -1e4, 1e4,
        [](ScheduleEntry& s) -> std::optional<std::array<double, 2>>& { return s.torsion; },
        "q_13d, q_23d: the torsional joints' setpoints"));
    v.push_back(E::optional_real("grasp_force", "N", 0, 1e4,
                                 [](ScheduleEntry& s) -> std::optional<double>& { return s.grasp_force; },
                                 "f_d: the grasp force"));
    Field<ScheduleEntry> ramp = E::real("ramp", "s", 0, 1e6, [](ScheduleEntry& s) -> double& { return s.ramp; },
                                        "0: a step; > 0: the new values are reached over this time");
    ramp.write = [](YAML::Emitter& e, const ScheduleEntry& s) {
      if (s.ramp > 0) e << YAML::Key << "ramp" << YAML::Value << s.ramp;
    };
    v.push_back(ramp);
    Field<ScheduleEntry> shape{"shape", "word", "", "linear, min-jerk", "linear",
                               "how a ramp blends: linearly, or 10 tau^3 - 15 tau^4 + 6 tau^5"};
    shape.read = [](ScheduleEntry& s, MapReader& m, const ReadContext&) {
      s.shape = m.word("shape", "linear", {"linear", "min-jerk"}) == "min-jerk" ? RampShape::MinJerk
                                                                                : RampShape::Linear;
    };
    shape.write = [](YAML::Emitter& e, const ScheduleEntry& s) {  // a step has no shape
      if (s.ramp > 0)
        e << YAML::Key << "shape" << YAML::Value
          << (s.shape == RampShape::MinJerk ? "min-jerk" : "linear");
    };
    v.push_back(shape);
    return v;
  }();
  return f;
}

Key schedule_key() {
  Key k{"schedule", "list of entries", "", "", "[]",
        "setpoint changes at increasing t; each entry's keys: task.schedule[].*"};
  k.entry = schedule_fields();
  k.read = [](RunConfig& c, MapReader& t, const ReadContext& ctx) {
    const YAML::Node* sch = t.take("schedule");
    if (!sch) return;
    if (!sch->IsSequence()) t.fail(*sch, "schedule: expected a list of setpoint changes");
    double last = -1;
    for (std::size_t i = 0; i < sch->size(); ++i) {
      MapReader e((*sch)[i], t.full("schedule." + std::to_string(i)), ctx.src);
      ScheduleEntry s;
      const YAML::Node& tn = e.require("t");
      for (const Field<ScheduleEntry>& f : schedule_fields()) f.read(s, e, ctx);
      if (s.t <= last) e.fail(tn, "t: schedule times must increase");
      last = s.t;
      e.finish();
      if (!c.schedule.empty() && c.schedule.back().t + c.schedule.back().ramp > s.t)
        e.fail(tn, "t: starts before the previous entry's ramp ends (at " +
                       std::to_string(c.schedule.back().t + c.schedule.back().ramp) + " s)");
      c.schedule.push_back(s);
    }
  };
  k.write = [](YAML::Emitter& e, const RunConfig& c) {
    e << YAML::Key << "schedule" << YAML::Value << YAML::BeginSeq;
    for (const ScheduleEntry& s : c.schedule) {
      e << YAML::Flow << YAML::BeginMap;
      for (const Field<ScheduleEntry>& f : schedule_fields()) f.write(e, s);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  };
  return k;
}

/// A mapping of declared fields (contact.friction).
Key mapping(const char* key, std::vector<Key> fields, const char* doc) {
  Key k{key, "mapping", "", "", "", doc};
  for (const Key& f : fields) k.def += (k.def.empty() ? "{" : ", ") + f.key + ": " + f.def;
  k.def += "}";
  k.sub = fields;
  k.read = [fields, key](RunConfig& c, MapReader& m, const ReadContext& ctx) {
    MapReader s = m.map(key);
    for (const Key& f : fields) f.read(c, s, ctx);
    s.finish();
  };
  k.write = [fields, key](YAML::Emitter& e, const RunConfig& c) {
    e << YAML::Key << key << YAML::Value << YAML::BeginMap;
    for (const Key& f : fields) f.write(e, c);
    e << YAML::EndMap;
  };
  return k;
}

/// The names of the variables a file records (all, standard, or names).
Key variables_key() {
  Key k{"variables", "list of names", "", "all, standard, or names of docs/file-format.md",
        "all (a run), standard (a study)", "what a file records"};
  k.read = [](RunConfig& c, MapReader& o, const ReadContext&) {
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
  };
  k.write = [](YAML::Emitter& e, const RunConfig& c) {
    if (c.output.variables)
      e << YAML::Key << "variables" << YAML::Value << YAML::Flow << *c.output.variables;
  };
  return k;
}

/// plugin_path: a list of folders (resolved against the root config's folder by plugin_dirs()).
Key folders_key() {
  Key k{"plugin_path", "list of folders", "", "", "[]",
        "more plugin folders, relative to the root config's folder"};
  k.read = [](RunConfig&, MapReader& t, const ReadContext&) { t.allow({"plugin_path"}); };
  k.write = [](YAML::Emitter& e, const RunConfig& c) {
    e << YAML::Key << "plugin_path" << YAML::Value << YAML::Flow << c.plugin_path;
  };
  return k;
}

/// The plugin of kind `kind`: {plugin, params}, its params the plugin's own.
Key plugin_key(const PluginKindInfo& info) {
  Key k{info.name, "{plugin, params}", "", std::string(info.name) + " plugin", info.default_plugin,
        info.summary};
  const PluginKind kind = info.kind;
  const std::string name = info.name, def = info.default_plugin;
  k.read = [kind, name, def](RunConfig& c, MapReader& m, const ReadContext& ctx) {
    const bool given = m.has(name);
    c.plugin(kind) = read_plugin(m, name, kind, def, ctx.reg);
    if (kind == PluginKind::Tangential && given)
      check_combination(c, ctx.reg, MapReader(m.node()[name], m.full(name), ctx.src));
    if (kind == PluginKind::Shape && m.has("size")) {  // object.size: a cube of that edge
      if (given)
        m.fail_key(name, "object.size (the cube's edge) and object.shape both give the object's "
                         "shape: give one (a cube: object.shape {plugin: box, params: {x: a, y: a, z: a}})");
      PluginChoice& box = c.plugin(kind);
      for (const char* edge : {"x", "y", "z"}) box.params.set(edge, c.hand.object_size);
    }
  };
  k.write = [kind, name](YAML::Emitter& e, const RunConfig& c) { emit_plugin(e, name, c.plugin(kind)); };
  return k;
}

struct SchemaKey {
  std::string section;  ///< "" (top level), "hand", ...
  Key key;
};

#define TORSIM_AT(expr) [](RunConfig & c) -> auto& { return expr; }

const std::vector<SchemaKey>& config_schema() {
  static const std::vector<SchemaKey> keys = [] {
    std::vector<SchemaKey> k;
    auto add = [&](const char* sec, Key key) { k.push_back({sec, std::move(key)}); };
    // The plugin key of each kind in section `sec`, in the table's order.
    auto plugins = [&](const char* sec) {
      for (const PluginKindInfo& i : kPluginKinds)
        if (std::string(i.section) == sec) add(sec, plugin_key(i));
    };
    // hand (Table I)
    add("hand", M::reals<3>("link_lengths", "m", 1e-6, 10,
                            [](RunConfig& c) { return c.hand.link_length.data(); }, "l_i1, l_i2, l_i3"));
    add("hand", M::reals<3>("link_masses", "kg", 1e-9, 1e3,
                            [](RunConfig& c) { return c.hand.link_mass.data(); }, "m_i1, m_i2, m_i3"));
    add("hand", M::real("fingertip_radius", "m", 1e-6, 1, TORSIM_AT(c.hand.tip_radius), "r_i"));
    add("hand", M::vec3_pair("bases", "m", -10, 10, TORSIM_AT(c.hand.base), "b_1, b_2: the finger bases"));
    // object
    add("object", M::real("mass", "kg", 1e-9, 1e3, TORSIM_AT(c.hand.object_mass), "the object's mass"));
    {
      // The cube's edge: shorthand for a box of three equal edges, read by
      // object.shape (which the config writes instead).
      Key size = M::real("size", "m", 1e-6, 10, TORSIM_AT(c.hand.object_size),
                         "the cube's edge: shorthand for object.shape {plugin: box, params: "
                         "{x: size, y: size, z: size}} (not with object.shape)");
      size.write = [](YAML::Emitter&, const RunConfig&) {};
      add("object", std::move(size));
    }
    add("object", M::real("gravity", "m/s^2", 0, 100, TORSIM_AT(c.hand.gravity),
                          "acts on the object only"));
    plugins("object");  // object.shape (plugin_kinds.hpp)
    // scenario (docs/model.md, the scenario)
    add("scenario", M::reals<3>("object_position", "m", -INFINITY, INFINITY,
                                [](RunConfig& c) { return c.object_position.data(); },
                                "x(0), the object at rest, R = I"));
    add("scenario", M::word("initial", "ik|joints", TORSIM_AT(c.initial),
                            "ik: the tips placed by inverse kinematics at the initial penetration; "
                            "joints: as given"));
    add("scenario", M::vec3_pair("joints", "rad", -10, 10, TORSIM_AT(c.joints),
                                 "q_1, q_2 (Table I): the elbow branch and q_i3(0) for ik"));
    add("scenario", M::optional_reals<2>(
                        "approach_angle", "rad", -1.5, 1.5, TORSIM_AT(c.approach_angle),
                        "beta_1, beta_2: the bases move along x so that each torsion axis makes "
                        "beta_i with its face's inward normal"));
    add("scenario", M::real("initial_noise", "rad", 0, 1, TORSIM_AT(c.initial_noise),
                            "std. dev. of a random offset of q_i3(0) (from seed)"));
    add("scenario", M::real_or_word("initial_penetration", "m", -1, 1, "equilibrium",
                                    TORSIM_AT(c.initial_penetration),
                                    "Delta r_i(0), or equilibrium: where the normal model's force "
                                    "is the grasp force"));
    // task
    add("task", M::real("grasp_force", "N", 0, 1e4, TORSIM_AT(c.grasp_force), "f_d"));
    add("task", schedule_key());
    // convergence: the bands the run's settling times are measured against
    add("convergence", M::real("position_tolerance", "m", 0, 1, TORSIM_AT(c.convergence.position),
                               "x~ has settled while its distance from x_d stays within this"));
    add("convergence", M::real("attitude_tolerance", "rad", 0, 10, TORSIM_AT(c.convergence.attitude),
                               "theta~ has settled while its error from theta_d stays within this (absolute)"));
    add("convergence", M::real("torsion_tolerance", "rad", 0, 10, TORSIM_AT(c.convergence.torsion),
                               "q_i3 has settled while its error from q_i3d stays within this (absolute)"));
    // contact
    plugins("contact");  // contact.normal, contact.torsion, ... (plugin_kinds.hpp)
    add("contact",
        mapping("friction",
                {M::real("mu", "1", 0, 1e6, TORSIM_AT(c.hand.friction_mu),
                         "the friction coefficient of the limit surface", /*lo_open=*/true),
                 M::real("poisson", "1", 0, 0.5, TORSIM_AT(c.hand.poisson),
                         "the fingertip's Poisson ratio: the shear modulus G = k_n (1 - nu)/(4 a) "
                         "from the normal law's stiffness k_n at t = 0, and with it Mindlin's "
                         "k_t = 8 G a/(2 - nu) and Lubkin's k_phi = 16 G a^3/3"),
                 M::word("patch", "hertz|uniform", TORSIM_AT(c.friction_patch),
                         "the patch's pressure: hertz (c = 3 pi/16, Hertz's radius sqrt(r dr)) or uniform (c = 2/3, "
                         "the geometric radius sqrt(2 r dr - dr^2))",
                         [](RunConfig& c) {
                           const bool hertz = c.friction_patch == "hertz";
                           c.hand.patch = hertz ? HandParams::Patch::Hertz
                                                : HandParams::Patch::Uniform;
                           c.hand.friction_c = hertz ? 3 * 3.14159265358979323846 / 16 : 2.0 / 3.0;
                         })},
                "the friction budget: the friction demand every run reports and the limit "
                "surface of a slipping tangential model"));
    add("contact", M::real("stabilization", "1/s", 0, 1e9, TORSIM_AT(c.hand.gamma),
                           "gamma: d/dt(A v) = -gamma A v"));
    // models, run
    plugins("");  // controller, integrator (plugin_kinds.hpp)
    add("", M::real("t_end", "s", 0, 1e7, TORSIM_AT(c.t_end),
                    "the simulated time (0: the record is the initial sample alone)"));
    add("", M::integer("max_steps", 1, 1e12, [](const RunConfig& c) -> long long { return c.max_steps; },
                       [](RunConfig& c, long long v) { c.max_steps = static_cast<long>(v); },
                       "a run taking more integrator steps is stopped as diverged"));
    add("", M::integer("seed", 0, 9007199254740992.0,
                       [](const RunConfig& c) -> long long { return static_cast<long long>(c.seed); },
                       [](RunConfig& c, long long v) { c.seed = static_cast<std::uint64_t>(v); },
                       "the seed of every random choice of the run"));
    // output
    add("output", M::real("dt", "s", 1e-9, 1e6, TORSIM_AT(c.output_dt),
                          "the output grid, at most 1e8 samples", false,
                          [](const RunConfig& c, MapReader& o) {
                            if (c.t_end / c.output_dt > kMaxSamples) {
                              std::ostringstream m;
                              m << "t_end / dt = " << c.t_end / c.output_dt
                                << " output samples, more than " << kMaxSamples
                                << ": a larger dt (or a shorter t_end)";
                              o.fail_key("dt", m.str());
                            }
                          }));
    add("output", variables_key());
    add("output", M::optional_choice("precision", "double", "single", TORSIM_AT(c.output.single),
                                     "double (a run), single (a study)",
                                     "the time series' floating-point type"));
    add("output", M::optional_integer("compression", 0, 9, TORSIM_AT(c.output.compression),
                                      "0 (a run), 1 (a study)",
                                      "deflate level (with shuffle), 0: none; a study's level 1 is torsim's "
                                      "own encoder, a deflate block per byte plane"));
    add("output", M::boolean("series", TORSIM_AT(c.output.series),
                             "false: per-run summaries only (studies)"));
    add("", folders_key());
    return k;
  }();
  return keys;
}
#undef TORSIM_AT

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
  for (const SchemaKey& k : config_schema()) {
    if (k.section.empty()) {
      if (section) section->finish();
      section.reset();
      open.clear();
      k.key.read(c, top, ctx);
      continue;
    }
    if (!section || open != k.section) {
      if (section) section->finish();
      section.emplace(top.map(k.section));
      open = k.section;
    }
    k.key.read(c, *section, ctx);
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
                                                      std::vector<std::string> chain,
                                                      std::vector<std::string>* files = nullptr);
std::pair<std::string, std::string> resolve_base(const std::string& file,
                                                 std::vector<Override>& overrides,
                                                 std::vector<std::string> chain = {},
                                                 std::vector<std::string>* files = nullptr) {
  return resolve_base_text(read_file(file), file, overrides, std::move(chain), files);
}

/// `text` as the contents of `file` (a relative base: is relative to its folder).
std::pair<std::string, std::string> resolve_base_text(const std::string& text,
                                                      const std::string& file,
                                                      std::vector<Override>& overrides,
                                                      std::vector<std::string> chain,
                                                      std::vector<std::string>* files) {
  if (files != nullptr) files->push_back(file);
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
  auto r = resolve_base(next, overrides, chain, files);
  overrides.insert(overrides.end(), mine.begin(), mine.end());
  return r;
}

}  // namespace

ConfigFile resolve_config_file(const std::string& file) {
  ConfigFile f;
  f.file = file;
  std::tie(f.root_text, f.root_file) = resolve_base(file, f.overrides, {}, &f.chain);
  return f;
}

namespace {
/// A --set without an origin is named by the file the user gave.
void name_the_sets(std::vector<Override>& all, std::size_t from, const std::string& file) {
  for (std::size_t k = from; k < all.size(); ++k)
    if (all[k].origin.empty())
      all[k].origin = file + " (--set " + all[k].path + "=" + all[k].value + ")";
}
}  // namespace

RunConfig load_config(const ConfigFile& file, const std::vector<Override>& overrides,
                      const Registry& registry) {
  std::vector<Override> all;
  all.reserve(file.overrides.size() + overrides.size());
  all.insert(all.end(), file.overrides.begin(), file.overrides.end());
  all.insert(all.end(), overrides.begin(), overrides.end());
  name_the_sets(all, file.overrides.size(), file.file);
  try {
    RunConfig c = load_config_text(file.root_text, file.root_file, all, registry);
    c.source = file.file;
    return c;
  } catch (const ConfigError& e) {
    // An error located in a base the user did not name: say which file they
    // gave and the chain to the base that holds the line.
    const std::string what = e.what();
    if (file.chain.size() < 2 || what.rfind(file.root_file + ":", 0) != 0) throw;
    std::string chain;
    for (std::size_t k = 1; k < file.chain.size(); ++k)
      chain += (k > 1 ? " -> " : "") + file.chain[k];
    throw ConfigError(file.file + " (base: " + chain + "): " + what);
  }
}

RunConfig load_config(const std::string& file, const std::vector<Override>& overrides,
                      const Registry& registry) {
  return load_config(resolve_config_file(file), overrides, registry);
}

RunConfig load_config_yaml(const std::string& text, const std::string& name,
                           const std::vector<Override>& overrides, const Registry& registry) {
  std::vector<Override> all;
  const auto [root_text, root_file] = resolve_base_text(text, name, all, {});
  const std::size_t own = all.size();
  all.insert(all.end(), overrides.begin(), overrides.end());
  name_the_sets(all, own, name);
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
  std::string out =
      "| key | type | unit | valid | default | meaning |\n|---|---|---|---|---|---|\n";
  auto esc = [](std::string t) {
    for (std::size_t at = 0; (at = t.find('|', at)) != std::string::npos; at += 2) t.replace(at, 1, "\\|");
    return t;
  };
  auto row = [&](const std::string& path, const auto& f) {
    out += "| `" + path + "` | " + esc(f.type) + " | " + f.unit + " | " + esc(f.valid) + " | " +
           esc(f.def) + " | " + esc(f.doc) + " |\n";
  };
  for (const SchemaKey& k : config_schema()) {
    const std::string path = k.section.empty() ? k.key.key : k.section + "." + k.key.key;
    row(path, k.key);
    for (const Key& f : k.key.sub) row(path + "." + f.key, f);
    for (const Field<ScheduleEntry>& f : k.key.entry) row(path + "[]." + f.key, f);
  }
  return out;
}

std::string read_input_file(const std::string& file, const char* what) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    throw ConfigError(file + ": cannot open the " + what + " file (" + std::strerror(errno) + ")");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0)
    throw ConfigError(file + ": cannot read the " + what + " file (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) {
    const char* kind = S_ISDIR(st.st_mode)    ? "a folder"
                       : S_ISFIFO(st.st_mode) ? "a FIFO"
                       : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "not a regular file";
    throw ConfigError(file + ": " + kind + ", not a " + what + " file (torsim reads " + what +
                      " files from regular files only)");
  }
  auto too_big = [&](std::uintmax_t n) {
    return ConfigError(file + ": " + std::to_string(n) + " bytes, more than the " +
                       std::to_string(kMaxInputBytes) + " a " + what + " file may have");
  };
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxInputBytes) throw too_big(static_cast<std::uintmax_t>(st.st_size));
  std::string text;
  char buf[65536];
  while (true) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw ConfigError(file + ": cannot read the " + what + " file (" + std::strerror(errno) + ")");
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > kMaxInputBytes) throw too_big(text.size());  // it grew while read
  }
  return text;
}

std::string to_yaml(const RunConfig& c) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  std::string open;
  for (const SchemaKey& k : config_schema()) {
    if (open != k.section) {
      if (!open.empty()) e << YAML::EndMap;
      open = k.section;
      if (!open.empty()) e << YAML::Key << open << YAML::Value << YAML::BeginMap;
    }
    k.key.write(e, c);
  }
  if (!open.empty()) e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace torsim
