#include "paper_controller.hpp"

#include <algorithm>
#include <cmath>

namespace torsim::plugins {

PaperLaw::PaperLaw(const ParamSet& p, Variant v)
    : variant_(v),
      kp_(p.real("kp_x"), p.real("kp_y"), 0),
      kv_(p.real("kv_x"), p.real("kv_y"), 0),
      c_(p.real("c_1"), p.real("c_2"), p.real("c_3")),
      kp_theta_(p.real("kp_theta")),
      kp_alpha_(v == Variant::NoTorsion ? 0.0 : p.real("kp_alpha")) {}

std::vector<ParamSpec> PaperNoTorsionController::params() {
  std::vector<ParamSpec> v = PaperLaw::params();
  v.erase(
      std::remove_if(v.begin(), v.end(), [](const ParamSpec& s) { return s.name == "kp_alpha"; }),
      v.end());
  return v;
}

std::vector<ParamSpec> OracleController::params() {
  std::vector<ParamSpec> v = PaperLaw::params();
  for (ParamSpec& s : v)
    if (s.name == "kv_x" || s.name == "kv_y") s.default_value = 20.0;
  return v;
}

std::vector<ParamSpec> PaperLaw::params() {
  const double inf = 1e12;
  return {real_param("kp_x", "N/m", 200, 0, inf, "position gain K_px(1,1)"),
          real_param("kp_y", "N/m", 200, 0, inf, "position gain K_px(2,2)"),
          real_param("kv_x", "N*s/m", 200, 0, inf, "position damping K_vx(1,1)"),
          real_param("kv_y", "N*s/m", 200, 0, inf, "position damping K_vx(2,2)"),
          real_param("kp_theta", "N*m/rad", 10, 0, inf, "attitude gain K_ptheta"),
          real_param("kp_alpha", "N*m/rad", 0.1, 0, inf, "torsion gain K_palpha(3,3)"),
          real_param("c_1", "N*m*s/rad", 0.1e-2, 0, inf, "joint damping C(1,1)"),
          real_param("c_2", "N*m*s/rad", 0.1e-2, 0, inf, "joint damping C(2,2)"),
          real_param("c_3", "N*m*s/rad", 2.0e-2, 0, inf, "joint damping C(3,3)")};
}

Controller::Result PaperLaw::do_evaluate(const std::array<FingerSense, 2>& f, const Setpoint& sp,
                                         const ObjectSense* object) const {
  const bool oracle = variant_ == Variant::Oracle && object != nullptr;
  const Vec3 dx0 = f[0].tip - f[1].tip;  // Δx_0, Eq. (16)
  const double len = dx0.norm();
  const Vec3 d = -dx0;  // x_02 − x_01
  // Virtual (Eq. 14) or, for the oracle, true object position and attitude.
  const Vec3 xt = oracle ? object->position : Vec3(0.5 * (f[0].tip + f[1].tip));
  const Vec3 xt_dot =
      oracle ? object->velocity : Vec3(0.5 * (f[0].tip_velocity + f[1].tip_velocity));
  const double theta =
      oracle ? std::atan2(object->R(1, 0), object->R(0, 0)) : std::atan2(d.y(), d.x());
  const double dtheta = theta - sp.attitude;
  const Vec3 dxt = xt - sp.position;
  // ∂θ̃/∂x_02 = (−d_y, d_x, 0)/‖d‖², ∂θ̃/∂x_01 = −∂θ̃/∂x_02.
  const Vec3 dtheta_dx2 = Vec3(-d.y(), d.x(), 0) / (len * len);
  const Vec3 pos_force = kp_.cwiseProduct(dxt) + kv_.cwiseProduct(xt_dot);

  Result r;
  for (int i = 0; i < 2; ++i) {
    const double sign = i == 0 ? -1.0 : 1.0;  // (−1)^i
    const Vec3 grad_theta = sign * dtheta_dx2;
    const Vec3 tip_force = sign * sp.grasp_force / len * dx0   // u_si
                           - pos_force                         // u_x̃i
                           - kp_theta_ * dtheta * grad_theta;  // u_θ̃i (gradient form)
    Vec3 u = f[i].J0.transpose() * tip_force;
    const double dq3 = f[i].q(2) - sp.torsion[i];
    u(2) -= kp_alpha_ * dq3;          // u_αi
    u -= c_.cwiseProduct(f[i].qdot);  // −C_i q̇_i, Eq. (17)
    r.u[i] = u;
    r.dissipation += f[i].qdot.dot(c_.cwiseProduct(f[i].qdot));
    r.potential += 0.5 * kp_alpha_ * dq3 * dq3;
    r.potential_rate -= kp_alpha_ * dq3 * sp.torsion_rate[i];  // ∂V/∂t through q_i3d
  }
  r.potential += sp.grasp_force * len;
  r.potential_rate += len * sp.grasp_force_rate;
  if (oracle) return r;  // the sensed terms are not potentials of q
  r.potential += dxt.dot(kp_.cwiseProduct(dxt)) + 0.5 * kp_theta_ * dtheta * dtheta;
  r.dissipation += 2 * xt_dot.dot(kv_.cwiseProduct(xt_dot));
  r.potential_rate +=
      -2 * dxt.dot(kp_.cwiseProduct(sp.position_rate)) - kp_theta_ * dtheta * sp.attitude_rate;
  return r;
}

}  // namespace torsim::plugins
