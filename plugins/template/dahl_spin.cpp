#include "dahl_spin.hpp"

#include <algorithm>
#include <cmath>

namespace my_lab {

DahlSpin::DahlSpin(const torsim::ParamSet& p)
    : sigma0_(p.real("sigma0")), mu_(p.real("mu")), b_(p.real("b")),
      relax_max_(p.real("relax_max")) {}

std::vector<torsim::ParamSpec> DahlSpin::params() {
  return {torsim::real_param("sigma0", "N*m/rad", 0.0141, 1e-9, 1e6,
                             "bristle stiffness (the paper's k_omega at its contact area)"),
          torsim::real_param("mu", "1", 1.0, 0, 1e6, "friction coefficient of the patch"),
          torsim::real_param("b", "N*m*s/rad", 4.2e-3, 0, 1e6, "viscous spin damping"),
          torsim::real_param("relax_max", "1/s", 1e4, 1, 1e12,
                             "cap of the relaxation rate sigma0 |s| / M_c")};
}

double DahlSpin::limit(const torsim::ContactState& c) const {
  const double a = torsim::ContactState::contact_radius(c.radius, c.penetration);
  return 3 * M_PI / 16 * mu_ * a * std::max(c.normal_force, 0.0);
}

void DahlSpin::do_state_edges(const torsim::ContactState& c, torsim::StateOut edge) const {
  edge[0] = limit(c) / sigma0_;
}

torsim::TorsionModel::Result DahlSpin::do_evaluate(const torsim::ContactState& c,
                                                   torsim::StateIn z,
                                                   torsim::StateOut zdot) const {
  // Called inside the right-hand side: no allocation, no I/O.
  const double s = c.normal.dot(c.omega_object - c.omega_tip);
  const double Mc = limit(c);
  const double relax =
      Mc > 0 ? std::min(sigma0_ * std::abs(s) / Mc, relax_max_) : relax_max_;
  zdot[0] = s - relax * z[0];
  Result r = Result::spin(c, sigma0_ * z[0] + b_ * s);  // −M r_X on the object, J_ωᵀ M r_X on the finger
  r.energy = 0.5 * sigma0_ * z[0] * z[0];
  r.dissipation = sigma0_ * relax * z[0] * z[0] + b_ * s * s;
  return r;
}

}  // namespace my_lab
