#include "template_slip.hpp"

#include <algorithm>

namespace my_lab {

TemplateSlip::TemplateSlip(const torsim::ParamSet& p) : k_(p.real("k")), b_(p.real("b")) {}

std::vector<torsim::ParamSpec> TemplateSlip::params() {
  return {torsim::real_param("k", "N/m", 2000, 1e-3, 1e9, "bristle stiffness"),
          torsim::real_param("b", "N*s/m", 0.2, 0, 1e6, "viscous shear damping")};
}

torsim::TangentialModel::Result TemplateSlip::do_evaluate(const torsim::ContactState& c,
                                                          torsim::StateIn z,
                                                          torsim::StateOut zdot) const {
  const Eigen::Vector2d zz(z[0], z[1]);
  const Eigen::Vector2d& v = c.slip_velocity;
  const double f_max = c.mu * std::max(c.normal_force, 1e-12);
  const double relax = k_ * v.norm() / f_max;  // [1/m · m/s]
  zdot[0] = v(0) - relax * zz(0);
  zdot[1] = v(1) - relax * zz(1);
  Result r;
  r.force = k_ * zz + b_ * v;
  r.moment = Result::carry_strain(c);  // it does not slip in rotation: the strain is carried whole
  r.energy = 0.5 * k_ * zz.squaredNorm();
  r.dissipation = k_ * relax * zz.squaredNorm() + b_ * v.squaredNorm() +
                  (r.moment - c.strain_moment).dot(c.rotation_rate);  // the strain's dampers
  return r;
}

}  // namespace my_lab
