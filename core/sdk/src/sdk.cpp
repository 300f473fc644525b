// Out-of-line members of the SDK's interfaces: their vtables and typeinfo
// live in the core library, shared by every plugin.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "torsim/controller.hpp"
#include "torsim/error.hpp"
#include "torsim/integrator.hpp"
#include "torsim/normal_model.hpp"
#include "torsim/params.hpp"
#include "torsim/plugin.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim {

Error::~Error() = default;
ConfigError::~ConfigError() = default;
PluginError::~PluginError() = default;
OutOfMemoryError::~OutOfMemoryError() = default;
PluginObject::~PluginObject() = default;
OdeProblem::~OdeProblem() = default;
OutputGrid::~OutputGrid() = default;

void Integrator::note_step(double dt) {
  if (stats_.steps == 0) {
    stats_.min_dt = stats_.max_dt = dt;
  } else {
    stats_.min_dt = std::min(stats_.min_dt, dt);
    stats_.max_dt = std::max(stats_.max_dt, dt);
  }
  ++stats_.steps;
}

namespace {
void check_forward(double t, double t_end) {
  if (!(t_end >= t)) {
    std::ostringstream m;
    m << "integrator asked to go back in time, from t = " << t << " to " << t_end;
    throw Error(m.str());
  }
}
}  // namespace

Integrator::Outcome Integrator::advance(OdeProblem& problem, double& t, Eigen::VectorXd& y,
                                        double t_end) {
  check_forward(t, t_end);
  if (t_end == t) return Outcome::Reached;
  return do_advance(problem, t, y, t_end);
}

Integrator::Outcome Integrator::advance(OdeProblem& problem, double& t, Eigen::VectorXd& y,
                                        double t_end, OutputGrid& out) {
  check_forward(t, t_end);
  if (!(out.next() > t)) {
    std::ostringstream m;
    m << "output time " << out.next() << " is not after the current time t = " << t;
    throw Error(m.str());
  }
  return do_advance_dense(problem, t, y, t_end, out);
}

Integrator::Outcome Integrator::do_advance_dense(OdeProblem& problem, double& t, Eigen::VectorXd& y,
                                                 double t_end, OutputGrid& out) {
  for (double tk = out.next(); tk <= t_end; tk = out.next()) {
    const Outcome o = tk > t ? do_advance(problem, t, y, tk) : Outcome::Reached;
    if (o != Outcome::Reached) return o;
    out.report(y);
  }
  return t < t_end ? do_advance(problem, t, y, t_end) : Outcome::Reached;
}

const char* to_string(ParamType t) {
  switch (t) {
    case ParamType::Real:
      return "real";
    case ParamType::Integer:
      return "integer";
    case ParamType::Boolean:
      return "boolean";
    case ParamType::Choice:
      return "choice";
  }
  return "?";
}

ParamSpec real_param(std::string name, std::string unit, double def, double min, double max,
                     std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::Real;
  s.unit = std::move(unit);
  s.default_value = def;
  s.min = min;
  s.max = max;
  s.doc = std::move(doc);
  return s;
}

ParamSpec integer_param(std::string name, std::string unit, std::int64_t def, std::int64_t min,
                        std::int64_t max, std::string doc) {
  ParamSpec s = real_param(std::move(name), std::move(unit), 0, static_cast<double>(min),
                           static_cast<double>(max), std::move(doc));
  s.type = ParamType::Integer;
  s.default_value = def;
  return s;
}

ParamSpec bool_param(std::string name, bool def, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::Boolean;
  s.default_value = def;
  s.doc = std::move(doc);
  return s;
}

ParamSpec choice_param(std::string name, std::string def, std::vector<std::string> choices,
                       std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::Choice;
  s.default_value = std::move(def);
  s.choices = std::move(choices);
  s.doc = std::move(doc);
  return s;
}

namespace {
std::string num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}
}  // namespace

std::string describe_range(const ParamSpec& s) {
  switch (s.type) {
    case ParamType::Real:
    case ParamType::Integer: {
      std::string r("[");
      r.append(num(s.min)).append(", ").append(num(s.max)).append("]");
      return r;
    }
    case ParamType::Boolean:
      return "true or false";
    case ParamType::Choice: {
      std::string r = "one of {";
      for (std::size_t i = 0; i < s.choices.size(); ++i) {
        if (i) r.append(", ");
        r.append(s.choices[i]);
      }
      r.append("}");
      return r;
    }
  }
  return "";
}

std::string format_value(const ParamValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return num(*d);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  return std::get<std::string>(v);
}

const ParamValue& ParamSet::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw Error("parameter '" + name + "' is not declared by this plugin");
  return it->second;
}

double ParamSet::real(const std::string& name) const {
  const ParamValue& v = get(name);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  throw Error("parameter '" + name + "' is not a real number");
}

std::int64_t ParamSet::integer(const std::string& name) const {
  if (const auto* i = std::get_if<std::int64_t>(&get(name))) return *i;
  throw Error("parameter '" + name + "' is not an integer");
}

bool ParamSet::boolean(const std::string& name) const {
  if (const auto* b = std::get_if<bool>(&get(name))) return *b;
  throw Error("parameter '" + name + "' is not a boolean");
}

const std::string& ParamSet::choice(const std::string& name) const {
  if (const auto* s = std::get_if<std::string>(&get(name))) return *s;
  throw Error("parameter '" + name + "' is not a choice");
}

ParamSet default_params(const std::vector<ParamSpec>& specs) {
  ParamSet p;
  for (const ParamSpec& s : specs) p.set(s.name, s.default_value);
  return p;
}

}  // namespace torsim
