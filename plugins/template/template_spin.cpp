#include "template_spin.hpp"

namespace my_lab {

TemplateSpin::TemplateSpin(const torsim::ParamSet& p) : k_(p.real("k")), b_(p.real("b")) {}

std::vector<torsim::ParamSpec> TemplateSpin::params() {
  return {torsim::real_param("k", "N*m/rad", 0.014, 0, 1e6, "spin stiffness"),
          torsim::real_param("b", "N*m*s/rad", 2.2e-3, 0, 1e6, "spin damping")};
}

torsim::TorsionModel::Result TemplateSpin::do_evaluate(const torsim::ContactState& c,
                                                       torsim::StateIn z,
                                                       torsim::StateOut zdot) const {
  // Called inside the right-hand side: no allocation, no I/O.
  const double spin = c.normal.dot(c.omega_object - c.omega_tip);
  zdot[0] = spin;  // φ̇
  const double M = k_ * z[0] + b_ * spin;
  Result r;
  r.object_torque = -M * c.normal;
  r.finger_torque = c.J_omega.transpose() * (M * c.normal);
  r.energy = 0.5 * k_ * z[0] * z[0];
  r.dissipation = b_ * spin * spin;
  return r;
}

}  // namespace my_lab
