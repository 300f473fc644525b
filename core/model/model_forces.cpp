// The stage of the plugins' forces: the controller (Eq. (17)), gravity, the
// normal and torsion models of both contacts (Eqs. (11)–(13)) and, for a
// compliant tangential model, the patch in series with the strain
// (tangential_model.hpp), summed into the generalized force Q; each
// model's state derivatives written into dy. With Checking, every plugin
// output is checked and the first non-finite one recorded.
#include <cmath>

#include "hand_eval.hpp"

namespace torsim {
namespace {

/// Records the first non-finite output; FiniteCheck<false> compiles to nothing
/// (the fast path of evaluate_models).
template <bool On>
struct FiniteCheck {
  HandSystem::NonFinite& first;
  bool armed = On && !first.found();  ///< nothing was found yet
  void operator()(PluginKind plugin, int contact, const char* what, double v) {
    if constexpr (On) {
      if (armed && !std::isfinite(v)) {
        first = {plugin, contact, what, v};
        armed = false;
      }
    }
  }
  void vec(PluginKind plugin, int contact, const char* what, const Vec3& v) {
    if constexpr (On)
      for (int k = 0; k < 3; ++k) (*this)(plugin, contact, what, v(k));
  }
  void span(PluginKind plugin, int contact, const char* what, const double* d, int n) {
    if constexpr (On)
      for (int k = 0; k < n; ++k) (*this)(plugin, contact, what, d[k]);
  }
};
}  // namespace

[[gnu::noinline]] TangentialModel::Result HandSystem::evaluate_patch(
    int i, ContactState& c, StateIn zt, const Eigen::VectorXd& y, Eigen::VectorXd& d,
    std::optional<PluginKind>& running) {
  // A compliant tangential model: the patch in series with the strain, which
  // it transmits to the bodies; its slip relieves the strain.
  const StateLayout& L = layout_;
  enter(running, PluginKind::Torsion);
  const TorsionModel::PatchStrain ps = torsion_->patch_strain(c, zt);
  c.strain_moment = ps.moment;
  c.strain_stiffness = ps.stiffness;
  c.strain_damping = ps.damping;
  c.tilt_stiffness = ps.tilt_stiffness;
  c.tilt_damping = ps.tilt_damping;
  enter(running, PluginKind::Tangential);
  const TangentialModel::Result gr = tangential_->evaluate(
      c, L.states(PluginKind::Tangential, i, y), L.states(PluginKind::Tangential, i, d));
  enter(running, PluginKind::Torsion);
  torsion_->relieve(c, zt, gr.slip_rotation, L.states(PluginKind::Torsion, i, d));
  switching_[static_cast<std::size_t>(i)] = gr.switching;
  return gr;
}

// Stage 3: the plugins' forces (controller, normal, torsion, tangential),
// their state derivatives in d, summed into e.Q. Each plugin output is
// checked when Checking: the first non-finite one (from a finite state) is
// recorded with its plugin, output and contact.
template <bool Checking>
void HandSystem::stage_model_forces(const Setpoint& sp, const Eigen::VectorXd& y,
                                    Eigen::VectorXd& d, const Sample* s, Eval& e,
                                    std::optional<PluginKind>& running) {
  const StateLayout& L = layout_;
  e.Q = Vec12::Zero();
  enter(running, PluginKind::Controller);
  if (controller_->uses_object_sensing()) {  // only for a controller using external sensing
    const ObjectSense object{e.x, e.xd, e.R, e.w};
    e.cr = controller_->evaluate(sense_, sp, &object);  // Eq. (17)
  } else {
    e.cr = controller_->evaluate(sense_, sp, nullptr);
  }
  FiniteCheck<Checking> check{non_finite_};
  check.vec(PluginKind::Controller, 0, "u (finger 1's joint torques)", e.cr.u[0]);
  check.vec(PluginKind::Controller, 1, "u (finger 2's joint torques)", e.cr.u[1]);
  check(PluginKind::Controller, -1, "potential", e.cr.potential);
  check(PluginKind::Controller, -1, "dissipation", e.cr.dissipation);
  check(PluginKind::Controller, -1, "potential_rate", e.cr.potential_rate);
  for (int i = 0; i < kFingers; ++i) e.Q.segment<3>(3 * i) = e.cr.u[i] - e.fk[i].coriolis;  // Eq. (11)
  e.Q(8) -= p_.object_mass * p_.gravity;                                                    // Eq. (12)
  if (isotropic_)
    e.Iw = ibar_ * e.w;  // I = R Ī Rᵀ with Ī = ibar I₃ (a cube, a sphere)
  else
    e.Iw.noalias() = e.R * inertia_body_.cwiseProduct(e.R.transpose() * e.w);  // I ω = R Ī Rᵀ ω
  e.Q.segment<3>(9) -= e.w.cross(e.Iw);  // Eq. (13)

  e.dissipation = e.cr.dissipation;
  e.contact_energy = 0;
  for (int i = 0; i < kFingers; ++i) {
    ContactState& c = contact_[static_cast<std::size_t>(i)];
    const ContactGeometry& g = e.g[i];
    const StateIn zn = L.states(PluginKind::Normal, i, y);
    const StateIn zt = L.states(PluginKind::Torsion, i, y);
    double* dyp = d.data();
    const int an = L.at(PluginKind::Normal, i), at = L.at(PluginKind::Torsion, i);
    const int nn = L.size_of(PluginKind::Normal), nt = L.size_of(PluginKind::Torsion);
    enter(running, PluginKind::Normal);
    const NormalModel::Result nr =
        normal_->evaluate(c, zn, L.states(PluginKind::Normal, i, d));
    check(PluginKind::Normal, i, "force", nr.force);
    check(PluginKind::Normal, i, "energy", nr.energy);
    check(PluginKind::Normal, i, "dissipation", nr.dissipation);
    check.span(PluginKind::Normal, i, "its state derivative", dyp + an, nn);
    c.normal_force = nr.force;
    enter(running, PluginKind::Torsion);
    const TorsionModel::Result tr =
        torsion_->evaluate(c, zt, L.states(PluginKind::Torsion, i, d));
    check.vec(PluginKind::Torsion, i, "object_torque", tr.object_torque);
    check.vec(PluginKind::Torsion, i, "finger_torque", tr.finger_torque);
    check(PluginKind::Torsion, i, "normal_force", tr.normal_force);
    check(PluginKind::Torsion, i, "energy", tr.energy);
    check(PluginKind::Torsion, i, "dissipation", tr.dissipation);
    check.span(PluginKind::Torsion, i, "its state derivative", dyp + at, nt);
    e.force[i] = nr.force + tr.normal_force;
    e.Q.noalias() -= e.force[i] * g.grad_penetration.transpose();  // Eqs. (11)–(13), f_i terms
    e.contact_energy += nr.energy + tr.energy;
    e.strain[i] = tr.energy;
    if (e.rolling) {  // the torsion model's torques and damping act on the bodies
      e.Q.segment<3>(3 * i) += tr.finger_torque;
      e.Q.segment<3>(9) += tr.object_torque;
      e.dissipation += nr.dissipation + tr.dissipation;
      if (s != nullptr) {
        e.spin_moment[i] = c.normal.dot(tr.object_torque);
        e.tilt_moment[i] = Eigen::Vector2d(c.tangent_y.dot(tr.object_torque),
                                           c.tangent_z.dot(tr.object_torque));
        e.slip[i] = Eigen::Vector2d(g.row_y.dot(e.v), g.row_z.dot(e.v));
      }
      continue;
    }
    // A slipping patch carries the strain: its force and moment act on the
    // bodies (the object −W, the finger J_ωᵀ W), its dissipation (the
    // strain's damper, now in series with it, included) replaces the
    // torsion model's.
    e.dissipation += nr.dissipation;
    e.slip[i] = Eigen::Vector2d(g.row_y.dot(e.v), g.row_z.dot(e.v));
    c.normal_force = e.force[i];
    c.slip_velocity = e.slip[i];
    c.rotation_rate = e.w - e.fk[i].omega;
    c.spin = c.normal.dot(c.rotation_rate);
    const TangentialModel::Result gr = evaluate_patch(i, c, zt, y, d, running);
    check.vec(PluginKind::Torsion, i, "the strain's moment on the patch", c.strain_moment);
    check(PluginKind::Torsion, i, "the strain's stiffness", c.strain_stiffness);
    check(PluginKind::Torsion, i, "the strain's damping", c.strain_damping);
    check(PluginKind::Torsion, i, "the strain's tilt stiffness", c.tilt_stiffness);
    check(PluginKind::Torsion, i, "the strain's tilt damping", c.tilt_damping);
    check(PluginKind::Tangential, i, "force (Y)", gr.force(0));
    check(PluginKind::Tangential, i, "force (Z)", gr.force(1));
    check.vec(PluginKind::Tangential, i, "moment", gr.moment);
    check.vec(PluginKind::Tangential, i, "slip_rotation", gr.slip_rotation);
    check(PluginKind::Tangential, i, "energy", gr.energy);
    check(PluginKind::Tangential, i, "dissipation", gr.dissipation);
    check.span(PluginKind::Tangential, i, "its state derivative",
               d.data() + L.at(PluginKind::Tangential, i), L.size_of(PluginKind::Tangential));
    check.span(PluginKind::Torsion, i, "its state derivative (relieved)", dyp + at, nt);
    e.Q.noalias() -= gr.force(0) * g.row_y.transpose() + gr.force(1) * g.row_z.transpose();
    e.Q.segment<3>(3 * i).noalias() += e.fk[i].Jw.transpose() * gr.moment;
    e.Q.segment<3>(9) -= gr.moment;
    e.dissipation += gr.dissipation;
    e.contact_energy += gr.energy;
    e.tangential_force[i] = gr.force;
    e.spin_moment[i] = -c.normal.dot(gr.moment);
    e.tilt_moment[i] = -Eigen::Vector2d(c.tangent_y.dot(gr.moment), c.tangent_z.dot(gr.moment));
    e.spin_slip[i] = c.normal.dot(gr.slip_rotation);
    e.patch[i] = {gr.sliding, gr.tilting, gr.slide_speed,
                  (gr.slip_rotation - e.spin_slip[i] * c.normal).norm(), gr.damper_force,
                  gr.damper_moment};
  }
  leave(running);
}

template void HandSystem::stage_model_forces<false>(const Setpoint&, const Eigen::VectorXd&,
                                                    Eigen::VectorXd&, const Sample*, Eval&,
                                                    std::optional<PluginKind>&);
template void HandSystem::stage_model_forces<true>(const Setpoint&, const Eigen::VectorXd&,
                                                   Eigen::VectorXd&, const Sample*, Eval&,
                                                   std::optional<PluginKind>&);

}  // namespace torsim
