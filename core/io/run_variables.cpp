// The run file's variables, dimensions, coordinates, attributes and status
// codes, declared once (torsim-run/1; docs/file-format.md is generated from
// them), and what torsim::core says about itself. No HDF5 here: the writer
// that follows these tables is run_writer.cpp, in torsim_files.
#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "run_record.hpp"
#include "run_variables.hpp"
#include "torsim/error.hpp"
#include "torsim/registry.hpp"

namespace torsim {

std::vector<LoadedPlugin> loaded_plugins(const RunConfig& c, const Registry& reg,
                                         const std::string& own_controller) {
  std::vector<LoadedPlugin> v;
  for (const PluginKindInfo& k : kPluginKinds) {
    if (k.kind == PluginKind::Controller && !own_controller.empty()) {
      v.push_back({own_controller, k.name, "", "python"});
      continue;
    }
    const PluginInfo& i = reg.find(k.kind, c.plugin(k.kind).name);
    v.push_back({i.name, to_string(i.kind), i.version, i.file});
  }
  return v;
}

std::string plugins_json(const std::vector<LoadedPlugin>& p) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const LoadedPlugin& l : p)
    j.push_back({{"name", l.name}, {"kind", l.kind}, {"version", l.version}, {"file", l.file}});
  return j.dump();
}

const char* torsim_version() {
  static const std::string v = std::string("torsim ") + TORSIM_VERSION_STRING + " (git " +
                               git_commit() + ")";
  return v.c_str();
}

const char* paper_reference() {
  return "Tahara, Maruta & Yamamoto, External Sensorless Dynamic Object Manipulation by a Dual "
         "Soft-Fingered Robotic Hand with Torsional Fingertip Motion";
}

std::vector<std::string> run_variable_names() {
  std::vector<std::string> n;
  for (const RunVariable& v : run_variables(RunResult{})) n.push_back(v.name);
  return n;
}

const std::vector<std::string>& standard_variables() {
  static const std::vector<std::string> s = {
      "q",           "object_position", "object_quaternion", "virtual_position",
      "virtual_attitude", "normal_force", "strain_potential", "strain_norm",
      "contact_locus", "rolling_force", "tangential_force", "friction_utilization",
      "energy",      "dissipated"};
  return s;
}

namespace detail {

template <std::array<Vec3, kFingers> Sample::*M>
void finger_vec3(const Sample& s, const Derived&, double* o) {
  for (int f = 0; f < kFingers; ++f)
    for (int k = 0; k < 3; ++k) o[3 * f + k] = (s.*M)[static_cast<std::size_t>(f)](k);
}
/// Every coefficient of a fixed-size vector member (Vec3, the quaternion, λ).
template <auto M>
void coeffs(const Sample& s, const Derived&, double* o) {
  const auto& v = s.*M;
  for (Eigen::Index k = 0; k < v.size(); ++k) o[k] = v(k);
}
template <std::array<double, kFingers> Sample::*M>
void per_finger(const Sample& s, const Derived&, double* o) {
  for (int f = 0; f < kFingers; ++f) o[f] = (s.*M)[static_cast<std::size_t>(f)];
}
template <std::array<Eigen::Vector2d, kFingers> Sample::*M>
void per_finger_dir(const Sample& s, const Derived&, double* o) {
  for (int f = 0; f < kFingers; ++f)
    for (int k = 0; k < 2; ++k) o[2 * f + k] = (s.*M)[static_cast<std::size_t>(f)](k);
}
template <double Sample::*M>
void scalar(const Sample& s, const Derived&, double* o) {
  o[0] = s.*M;
}
template <double FrictionDemand::*M>
void demand(const Sample&, const Derived& d, double* o) {
  for (int f = 0; f < kFingers; ++f) o[f] = d.fd[static_cast<std::size_t>(f)].*M;
}

const std::vector<VariableSpec>& variable_specs() {
  static const std::vector<VariableSpec> specs = [] {
    const std::vector<std::string> fj = {"time", "finger", "joint"}, fx = {"time", "finger", "xyz"},
                                    x = {"time", "xyz"}, t = {"time"}, f = {"time", "finger"},
                                    fd = {"time", "finger", "dir"};
    std::vector<VariableSpec> v = {
        {"q", fj, "rad", "joint angle", finger_vec3<&Sample::q>},
        {"qdot", fj, "rad/s", "joint velocity", finger_vec3<&Sample::qd>},
        {"u", fj, "N m", "joint torque", finger_vec3<&Sample::u>},
        {"tip_position", fx, "m", "fingertip centre x_0i", finger_vec3<&Sample::tip>},
        {"object_position", x, "m", "object centre of mass x", coeffs<&Sample::x>},
        {"object_velocity", x, "m/s", "object velocity", coeffs<&Sample::xd>},
        {"object_omega", x, "rad/s", "object angular velocity (inertial frame)", coeffs<&Sample::w>},
        {"object_quaternion", {"time", "quat"}, "1", "object attitude (w, x, y, z)",
         coeffs<&Sample::quat>},
        {"virtual_position", x, "m", "virtual object position x~ (Eq. 14)",
         coeffs<&Sample::virtual_position>},
        {"virtual_attitude", t, "rad", "virtual object attitude theta~ (Eq. 14)",
         scalar<&Sample::virtual_attitude>},
        {"setpoint_position", x, "m", "desired virtual position x_d",
         [](const Sample& s, const Derived&, double* o) {
           for (int k = 0; k < 3; ++k) o[k] = s.setpoint.position(k);
         }},
        {"setpoint_attitude", t, "rad", "desired virtual attitude theta_d",
         [](const Sample& s, const Derived&, double* o) { o[0] = s.setpoint.attitude; }},
        {"setpoint_torsion", f, "rad", "desired torsion angle q_i3d",
         [](const Sample& s, const Derived&, double* o) {
           for (int k = 0; k < kFingers; ++k) o[k] = s.setpoint.torsion[static_cast<std::size_t>(k)];
         }},
        {"setpoint_grasp_force", t, "N", "desired grasping force f_d",
         [](const Sample& s, const Derived&, double* o) { o[0] = s.setpoint.grasp_force; }},
        {"penetration", f, "m", "fingertip penetration Delta r_i (Eq. 7)",
         per_finger<&Sample::penetration>},
        {"normal_force", f, "N", "grasping force f_i (Eq. 8)", per_finger<&Sample::normal_force>},
        {"strain_potential", f, "J", "torsional strain potential K_omega_i (Eq. 9)",
         per_finger<&Sample::strain_energy>},
        {"strain_norm", f, "rad", "torsion model state norm |Omega_obj - Omega_qi|",
         per_finger<&Sample::strain_norm>},
        {"rolling_force", fd, "N", "rolling constraint force lambda_Yi, lambda_Zi",
         coeffs<&Sample::lambda>},
        {"tangential_force", fd, "N",
         "tangential contact force F_t,i along (Y, Z) (lambda_i for rolling)",
         per_finger_dir<&Sample::tangential_force>},
        {"slip_velocity", fd, "m/s",
         "relative sliding velocity of the contact points A_i v along (Y, Z)",
         per_finger_dir<&Sample::slip_velocity>},
        {"spin_moment", f, "N m", "spin moment r_X . tau_i of the torsion model on the object",
         per_finger<&Sample::spin_moment>},
        {"spin_slip_rate", f, "rad/s", "spin slip rate sigma_i of the patch (0 for rolling)",
         per_finger<&Sample::spin_slip>},
        {"patch_sliding", f, "1", "1 while the friction pair is on its limit surface (slides)",
         [](const Sample& s, const Derived&, double* o) {
           for (int k = 0; k < kFingers; ++k) o[k] = s.patch[static_cast<std::size_t>(k)].sliding;
         }},
        {"patch_tilting", f, "1", "1 while the in-plane moment is at its bound (the patch rolls)",
         [](const Sample& s, const Derived&, double* o) {
           for (int k = 0; k < kFingers; ++k) o[k] = s.patch[static_cast<std::size_t>(k)].tilting;
         }},
        {"slide_speed", f, "m/s", "the slider's sliding speed (A_i v less the bristles' rate)",
         [](const Sample& s, const Derived&, double* o) {
           for (int k = 0; k < kFingers; ++k) o[k] = s.patch[static_cast<std::size_t>(k)].slide_speed;
         }},
        {"tilt_slip_rate", f, "rad/s", "the patch's in-plane (rolling) slip rate |sigma_t|",
         [](const Sample& s, const Derived&, double* o) {
           for (int k = 0; k < kFingers; ++k) o[k] = s.patch[static_cast<std::size_t>(k)].tilt_slip;
         }},
        {"damper_force", fd, "N", "the viscous share of the patch's tangential force (in series)",
         [](const Sample& s, const Derived&, double* o) {
           for (int k = 0; k < kFingers; ++k)
             for (int j = 0; j < 2; ++j) o[2 * k + j] = s.patch[static_cast<std::size_t>(k)].damper_force(j);
         }},
        {"damper_moment", fx, "N m", "the viscous share of the patch's moment (in series)",
         [](const Sample& s, const Derived&, double* o) {
           for (int k = 0; k < kFingers; ++k)
             for (int j = 0; j < 3; ++j) o[3 * k + j] = s.patch[static_cast<std::size_t>(k)].damper_moment(j);
         }},
        {"tilt_moment", fd, "N m",
         "moment of the torsion model on the object about the contact plane's axes (r_Y, r_Z)",
         per_finger_dir<&Sample::tilt_moment>},
        {"patch_radius", f, "m",
         "friction patch radius a_i (hertz: sqrt(r dr); uniform: sqrt(2 r dr - dr^2))",
         demand<&FrictionDemand::patch_radius>},
        {"tangential_ratio", f, "1", "tangential friction demand |F_t,i| / f_i",
         demand<&FrictionDemand::tangential_ratio>},
        {"torsional_ratio", f, "1", "torsional friction demand |M_i| / (f_i a_i)",
         demand<&FrictionDemand::torsional_ratio>},
        {"friction_utilization", f, "1",
         "limit-surface utilization (|F_t|/(mu f))^2 + (|M|/(c mu f a))^2 (slip at 1)",
         demand<&FrictionDemand::utilization>},
        {"mu_needed", f, "1", "friction coefficient at which the utilization would be 1",
         demand<&FrictionDemand::mu_needed>},
        {"rolling_ratio", f, "1",
         "rolling demand |M_t| / (f a): the centre of pressure's offset over the patch radius "
         "(a patch carries at most 1)",
         demand<&FrictionDemand::rolling_ratio>},
        {"contact_locus", fd, "m",
         "the contact point's y and z in the object frame (Y_i, Z_i, Eq. 2: on the cube's face)",
         per_finger_dir<&Sample::locus>},
        {"energy", t, "J", "total energy E (kinetic + potentials)", scalar<&Sample::energy>},
        {"energy_rate", t, "W", "dE/dt = dW/dt - D: the setpoints' power less the dissipation",
         scalar<&Sample::energy_rate>},
        {"dissipated", t, "J", "energy dissipated since t = 0", scalar<&Sample::dissipated>},
        {"setpoint_work", t, "J", "work done by setpoint changes since t = 0",
         scalar<&Sample::setpoint_work>},
        {"audit_residual", t, "J", "E + dissipated - E(0) - setpoint_work",
         [](const Sample& s, const Derived& d, double* o) {
           o[0] = s.energy + s.dissipated - d.initial_energy - s.setpoint_work;
         }},
        {"constraint_residual", t, "m/s", "rolling constraint residual |A v|",
         scalar<&Sample::constraint_residual>}};
    for (VariableSpec& e : v) {
      e.width = 1;
      for (std::size_t k = 1; k < e.dims.size(); ++k) e.width *= dimension_size(e.dims[k], 0);
    }
    return v;
  }();
  return specs;
}

void derive(const Sample& s, const HandParams& hand, Derived& d) {
  for (int f = 0; f < kFingers; ++f)
    d.fd[static_cast<std::size_t>(f)] = friction_demand(s, f, hand);
}

}  // namespace detail

using detail::Derived;
using detail::VariableSpec;
using detail::variable_specs;

std::vector<RunVariable> run_variables(const RunResult& r) {
  const std::vector<VariableSpec>& specs = variable_specs();
  const std::size_t n = r.samples.size();
  std::vector<RunVariable> out(specs.size());
  for (std::size_t k = 0; k < specs.size(); ++k) {
    RunVariable& v = out[k];
    v.name = specs[k].name;
    v.units = specs[k].units;
    v.long_name = specs[k].long_name;
    v.dims = specs[k].dims;
    for (const std::string& d : v.dims) v.shape.push_back(dimension_size(d, n));
    v.data.resize(n * specs[k].width);
  }
  Derived d;
  d.initial_energy = r.initial_energy;
  for (std::size_t i = 0; i < n; ++i) {
    derive(r.samples[i], r.hand, d);
    for (std::size_t k = 0; k < specs.size(); ++k)
      specs[k].fill(r.samples[i], d, out[k].data.data() + i * specs[k].width);
  }
  return out;
}

std::vector<RunNumber> run_numbers(const RunResult& r) {
  auto n = [](long v) { return static_cast<double>(v); };
  auto flag = [](bool b) { return b ? 1.0 : 0.0; };
  const ConvergenceRecord& c = r.convergence;
  return {{"status_time", r.status_time, false, "s", "time the run stopped (t_end when ok)"},
          {"integrator_steps", n(r.stats.steps), true, "1", "accepted integrator steps"},
          {"integrator_rejected", n(r.stats.rejected), true, "1", "rejected integrator steps"},
          {"integrator_evaluations", n(r.stats.evaluations), true, "1",
           "right-hand-side evaluations"},
          {"integrator_jacobians", n(r.stats.jacobians), true, "1", "Jacobians formed"},
          {"integrator_factorizations", n(r.stats.factorizations), true, "1",
           "Newton matrices factorized"},
          {"integrator_events", n(r.stats.events), true, "1",
           "steps ended at a switch of a piecewise law (a slider starting or stopping to slip)"},
          {"integrator_min_dt", r.stats.min_dt, false, "s", "smallest accepted step"},
          {"integrator_max_dt", r.stats.max_dt, false, "s", "largest accepted step"},
          {"wall_time", r.wall_seconds, false, "s", "wall time of the run's integration"},
          {"max_constraint_residual", r.max_constraint_residual, false, "m/s",
           "max |A v| over the samples"},
          {"max_audit_residual", r.max_audit_residual, false, "J",
           "max |E + D - E0 - W| over the samples (the energy audit)"},
          // convergence (ConvergenceRecord): x~, theta~, q_13, q_23 on their setpoints
          {"settling_time_position", c.settling_time[0], false, "s",
           "time the error of x~ (its distance from x_d) took to settle within convergence.position_tolerance after x_d last "
           "changed (NaN: not settled at the end)"},
          {"settling_time_attitude", c.settling_time[1], false, "s",
           "time the error of theta~ took to settle within convergence.attitude_tolerance after "
           "theta_d last changed (NaN: not settled)"},
          {"settling_time_torsion_1", c.settling_time[2], false, "s",
           "time the error of q_13 took to settle within convergence.torsion_tolerance (NaN: not settled)"},
          {"settling_time_torsion_2", c.settling_time[3], false, "s",
           "time the error of q_23 took to settle within convergence.torsion_tolerance (NaN: not settled)"},
          {"converged_position", flag(c.converged[0]), true, "1",
           "1 if the error of x~ ends within convergence.position_tolerance"},
          {"converged_attitude", flag(c.converged[1]), true, "1",
           "1 if the error of theta~ ends within convergence.attitude_tolerance"},
          {"converged_torsion_1", flag(c.converged[2]), true, "1",
           "1 if the error of q_13 ends within convergence.torsion_tolerance"},
          {"converged_torsion_2", flag(c.converged[3]), true, "1",
           "1 if the error of q_23 ends within convergence.torsion_tolerance"},
          {"final_error_position", c.final_error[0], false, "m", "the distance of x~ from x_d at the last sample"},
          {"final_error_attitude", c.final_error[1], false, "rad", "the error of theta~ from theta_d at the last sample (absolute)"},
          {"final_error_torsion_1", c.final_error[2], false, "rad", "the error of q_13 from q_13d at the last sample (absolute)"},
          {"final_error_torsion_2", c.final_error[3], false, "rad", "the error of q_23 from q_23d at the last sample (absolute)"},
          {"energy_decreasing", flag(c.energy_decreasing), true, "1",
           "1 if E (kinetic + potentials, the strain included) never rose by more than 1e-8 E(0) "
           "between samples while every setpoint held"},
          {"energy_increase_max", c.energy_increase_max, false, "J",
           "the largest rise of E between samples while every setpoint held"}};
}

const std::vector<Dimension>& run_dimensions() {
  static const std::vector<Dimension> d = {
      {"time", 0, {}, {}, "s", "time"},
      {"finger", 2, {1, 2}, {}, "1", "finger index i"},
      {"joint", 3, {1, 2, 3}, {}, "1", "joint index j (3: torsional fingertip joint)"},
      {"xyz", 3, {}, {"x", "y", "z"}, nullptr, "inertial axis"},
      {"quat", 4, {}, {"w", "x", "y", "z"}, nullptr, "quaternion component"},
      {"dir", 2, {}, {"Y", "Z"}, nullptr, "object-frame tangent direction"}};
  return d;
}

std::size_t dimension_size(const std::string& name, std::size_t n_time) {
  for (const Dimension& d : run_dimensions())
    if (name == d.name) return d.size ? d.size : n_time;
  throw Error("no dimension '" + name + "'");
}

const std::vector<std::string>& status_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const RunStatusInfo& i : kRunStatuses) v.emplace_back(i.name);
    return v;
  }();
  return names;
}

int status_code(const std::string& s) {
  if (s.empty()) return info_of(RunStatus::Missing).code;  // no run wrote this row
  const std::optional<RunStatus> st = run_status_named(s);
  return info_of(st.value_or(RunStatus::Failed)).code;
}

std::string run_file_reference_markdown() {
  std::string out = "### Dimensions\n\n| name | size | values | long_name |\n|---|---|---|---|\n";
  for (const Dimension& d : run_dimensions()) {
    std::string values;
    for (double v : d.values) values += (values.empty() ? "" : ", ") + std::to_string(static_cast<int>(v));
    for (const char* l : d.labels) values += (values.empty() ? "\"" : ", \"") + std::string(l) + "\"";
    if (!d.size) values = "the output grid [" + std::string(d.units) + "]";
    out += "| `" + std::string(d.name) + "` | " + (d.size ? std::to_string(d.size) : "N") + " | " +
           values + " | " + d.long_name + " |\n";
  }
  out += "\n### Variables (float64, or float32 with `output.precision: single`)\n\n"
         "| name | dims | units | long_name |\n|---|---|---|---|\n";
  RunResult empty;
  for (const RunVariable& v : run_variables(empty)) {
    std::string dims;
    for (const std::string& d : v.dims) dims += (dims.empty() ? "" : ", ") + d;
    std::string ln = v.long_name;
    for (std::size_t at = 0; (at = ln.find('|', at)) != std::string::npos; at += 2) ln.replace(at, 1, "\\|");
    out += "| `" + v.name + "` | " + dims + " | " + v.units + " | " + ln + " |\n";
  }
  out += "\n### Root attributes\n\n| name | type |\n|---|---|\n";
  for (const RunAttribute& a : run_attributes(empty, RunMetadata{}))
    out += "| `" + std::string(a.name) + "` | " +
           (a.type == RunAttribute::Type::Text ? "text"
            : a.type == RunAttribute::Type::Real ? "float64" : "int64") + " |\n";
  out += "\n### Status codes (a run file's `status`, a study file's int8 `status`)\n\n"
         "| code | name | counted as | meaning |\n|---|---|---|---|\n";
  constexpr const char* kClass[] = {"ok", "stopped early", "failed", "missing"};
  for (const RunStatusInfo& i : kRunStatuses)
    out += "| " + std::to_string(i.code) + " | `" + i.name + "` | " +
           kClass[static_cast<int>(i.cls)] + " | " + i.meaning + " |\n";
  return out;
}

std::vector<RunCoordinate> run_coordinates(const RunResult& r) {
  std::vector<RunCoordinate> out;
  for (const Dimension& d : run_dimensions())
    out.push_back({d.name, d.size ? d.values : r.time, d.labels, d.units, d.long_name, d.integer()});
  return out;
}

std::vector<RunAttribute> run_attributes(const RunResult& r, const RunMetadata& meta) {
  std::vector<RunAttribute> a;
  auto text = [&](const char* name, std::string v) {
    a.push_back({name, RunAttribute::Type::Text, std::move(v), 0, 0});
  };
  text("schema", "torsim-run/1");
  text("Conventions", "CF-1.8");
  text("title", "torsim run: a dual soft-fingered hand with torsional fingertips holding a cube");
  text("source", torsim_version());
  text("history", meta.history);
  text("references", paper_reference());
  text("config_yaml", meta.config_yaml);
  text("git_commit", git_commit());
  text("plugins", plugins_json(meta.plugins));
  text("status", to_string(r.status));
  // The statuses a run reports itself (a study's rows add missing, crashed, timeout).
  std::string flags;
  for (const RunStatusInfo& i : kRunStatuses)
    if (i.by == StatusBy::Run) flags += (flags.empty() ? "" : ", ") + std::string(i.name);
  text("status_flags", flags);
  text("status_message", r.status_message);
  // Each patch's elastic constants at t = 0 (ContactState::Elastic).
  struct Constant {
    const char* name[2];
    double (*of)(const ContactState::Elastic&);
  };
  static const Constant kConstants[] = {
      {{"patch_normal_stiffness_1", "patch_normal_stiffness_2"},
       [](const ContactState::Elastic& e) { return e.normal_stiffness; }},
      {{"patch_radius0_1", "patch_radius0_2"},
       [](const ContactState::Elastic& e) { return e.patch_radius; }},
      {{"patch_poisson_1", "patch_poisson_2"},
       [](const ContactState::Elastic& e) { return e.poisson; }},
      {{"patch_shear_modulus_1", "patch_shear_modulus_2"},
       [](const ContactState::Elastic& e) { return e.shear_modulus; }},
      {{"patch_mindlin_stiffness_1", "patch_mindlin_stiffness_2"},
       [](const ContactState::Elastic& e) { return e.mindlin(); }},
      {{"patch_lubkin_stiffness_1", "patch_lubkin_stiffness_2"},
       [](const ContactState::Elastic& e) { return e.lubkin(); }}};
  for (const Constant& k : kConstants)
    for (int i = 0; i < kFingers; ++i)
      a.push_back({k.name[i], RunAttribute::Type::Real, {}, k.of(r.elastic[static_cast<std::size_t>(i)]), 0});
  // What each slipping patch did over the run (PatchTotals).
  struct Total {
    const char* name[2];
    double (*of)(const PatchTotals&);
  };
  static const Total kTotals[] = {
      {{"sliding_time_1", "sliding_time_2"}, [](const PatchTotals& p) { return p.sliding_time; }},
      {{"tilting_time_1", "tilting_time_2"}, [](const PatchTotals& p) { return p.tilting_time; }},
      {{"slide_distance_1", "slide_distance_2"}, [](const PatchTotals& p) { return p.slide_distance; }},
      {{"spin_slip_angle_1", "spin_slip_angle_2"}, [](const PatchTotals& p) { return p.spin_slip_angle; }},
      {{"tilt_slip_angle_1", "tilt_slip_angle_2"}, [](const PatchTotals& p) { return p.tilt_slip_angle; }}};
  for (const Total& k : kTotals)
    for (int i = 0; i < kFingers; ++i)
      a.push_back({k.name[i], RunAttribute::Type::Real, {}, k.of(r.patch[static_cast<std::size_t>(i)]), 0});
  for (int i = 0; i < kFingers; ++i)
    a.push_back({i == 0 ? "slips_1" : "slips_2", RunAttribute::Type::Integer, {}, 0,
                 r.patch[static_cast<std::size_t>(i)].slips});
  for (const RunNumber& n : run_numbers(r)) {
    if (n.count)
      a.push_back({n.name, RunAttribute::Type::Integer, {}, 0, static_cast<long>(n.value)});
    else
      a.push_back({n.name, RunAttribute::Type::Real, {}, n.value, 0});
  }
  return a;
}

std::string output_target(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p(path);
  for (int hops = 0; fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    if (hops > 32) throw Error(path + ": too many levels of symbolic links");
    const fs::path to = fs::read_symlink(p, ec);
    if (ec) throw Error(path + ": cannot read the symbolic link: " + ec.message());
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  const fs::file_status st = fs::status(p, ec);
  if (fs::exists(st)) {
    if (fs::is_directory(st))
      throw Error(path + " is a folder: give a file name (e.g. " + (fs::path(path) / "run.h5").string() +
                  ")");
    if (!fs::is_regular_file(st))
      throw Error(path + " is not a regular file (a device, pipe or socket): torsim does not "
                         "replace it");
  }
  return p.lexically_normal().string();
}

}  // namespace torsim
