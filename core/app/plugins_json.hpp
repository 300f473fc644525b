// `torsim plugins --json` and torsim.plugins(): the registry as JSON
// (nlohmann-json), a front end's presentation of what the engine found.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "torsim/registry.hpp"

namespace torsim::app {

namespace detail {
nlohmann::ordered_json json_value(const ParamValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return *i;
  if (const auto* b = std::get_if<bool>(&v)) return *b;
  return std::get<std::string>(v);
}
/// A bound: a number, or null when unbounded (JSON has no infinity).
nlohmann::ordered_json json_bound(double x, ParamType t) {
  if (!std::isfinite(x)) return nullptr;
  if (t == ParamType::Integer) return static_cast<std::int64_t>(x);
  return x;
}
}  // namespace detail

/// The plugin kinds (name, config key, default plugin, summary), the search
/// path, the plugins of `kind` (all if empty) with their
/// parameter tables, and the failures, as JSON (torsim plugins --json and
/// torsim.plugins()): numbers as numbers, ranges as [min, max] (null:
/// unbounded), every string escaped.
inline std::string plugins_json(const Registry& reg, const std::string& kind = "") {
  nlohmann::ordered_json out;
  out["kinds"] = nlohmann::ordered_json::array();  // plugin_kinds.hpp, in its order
  for (const PluginKindInfo& k : kPluginKinds)
    out["kinds"].push_back({{"name", k.name}, {"config_key", config_key(k.kind)},
                            {"default", k.default_plugin}, {"summary", k.summary}});
  out["search_path"] = reg.search_path();
  out["plugins"] = nlohmann::ordered_json::array();
  for (const PluginInfo& p : reg.plugins()) {
    if (!kind.empty() && kind != to_string(p.kind)) continue;
    nlohmann::ordered_json params = nlohmann::ordered_json::array();
    for (const ParamSpec& s : p.params) {
      nlohmann::ordered_json q;
      q["name"] = s.name;
      q["type"] = to_string(s.type);
      q["unit"] = s.unit;
      q["default"] = detail::json_value(s.default_value);
      if (s.type == ParamType::Choice)
        q["choices"] = s.choices;
      else if (s.type != ParamType::Boolean)
        q["range"] = {detail::json_bound(s.min, s.type), detail::json_bound(s.max, s.type)};
      q["doc"] = s.doc;
      params.push_back(std::move(q));
    }
    out["plugins"].push_back({{"name", p.name},
                              {"kind", to_string(p.kind)},
                              {"version", p.version},
                              {"file", p.file},
                              {"summary", p.summary},
                              {"conflicts", p.conflicts},
                              {"params", std::move(params)}});
  }
  out["failures"] = nlohmann::ordered_json::array();
  for (const PluginFailure& f : reg.failures())
    out["failures"].push_back({{"file", f.file}, {"reason", f.reason}});
  return out.dump(1);
}


}  // namespace torsim::app
