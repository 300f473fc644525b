// Typed plugin parameters. A plugin declares each parameter it reads with a
// name, type, unit, default, valid range and one sentence of documentation;
// the core validates configurations against the declaration, fills in the
// defaults and hands the plugin a ParamSet holding every declared value.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "torsim/export.hpp"

namespace torsim {

enum class ParamType { Real, Integer, Boolean, Choice };

TORSIM_API const char* to_string(ParamType t);

using ParamValue = std::variant<double, std::int64_t, bool, std::string>;

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Real;
  std::string unit;  ///< SI unit, "1" for dimensionless, "" for non-numeric
  ParamValue default_value;
  double min = -std::numeric_limits<double>::infinity();  ///< inclusive
  double max = std::numeric_limits<double>::infinity();   ///< inclusive
  std::vector<std::string> choices;                       ///< for Choice
  std::string doc;
};

/// Declares a real parameter valid in [min, max].
TORSIM_API ParamSpec real_param(std::string name, std::string unit, double def, double min,
                                double max, std::string doc);
/// Declares an integer parameter valid in [min, max].
TORSIM_API ParamSpec integer_param(std::string name, std::string unit, std::int64_t def,
                                   std::int64_t min, std::int64_t max, std::string doc);
TORSIM_API ParamSpec bool_param(std::string name, bool def, std::string doc);
/// Declares a parameter taking one of a fixed set of words.
TORSIM_API ParamSpec choice_param(std::string name, std::string def,
                                  std::vector<std::string> choices, std::string doc);

/// Describes the valid range of a parameter, e.g. "[0, inf)" or "one of {a, b}".
TORSIM_API std::string describe_range(const ParamSpec& spec);
/// Renders a value as YAML scalar text.
TORSIM_API std::string format_value(const ParamValue& v);

/// The validated values of every declared parameter of one plugin instance.
class TORSIM_API ParamSet {
 public:
  ParamSet() = default;
  void set(const std::string& name, ParamValue v) { values_[name] = std::move(v); }
  bool has(const std::string& name) const { return values_.count(name) != 0; }

  /// Accessors throw torsim::Error if the name is not declared or of another type.
  double real(const std::string& name) const;
  std::int64_t integer(const std::string& name) const;
  bool boolean(const std::string& name) const;
  const std::string& choice(const std::string& name) const;

  const std::map<std::string, ParamValue>& values() const { return values_; }

 private:
  const ParamValue& get(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
};

/// The defaults of a declaration, as a ParamSet.
TORSIM_API ParamSet default_params(const std::vector<ParamSpec>& specs);

}  // namespace torsim
