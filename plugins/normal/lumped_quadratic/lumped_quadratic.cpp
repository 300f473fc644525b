#include "lumped_quadratic.hpp"

namespace torsim::plugins {

LumpedQuadratic::LumpedQuadratic(const ParamSet& p) : k_f_(p.real("k_f")), c_b_(p.real("c_b")) {}

std::vector<ParamSpec> LumpedQuadratic::params() {
  return {real_param("k_f", "N/m^2", 2.0e5, 0, 1e12, "stiffness k_f of f = k_f dr^2 (Table I)"),
          real_param("c_b", "N*s/m^3", 1000, 0, 1e9,
                     "viscosity per contact area: b_f = c_b * pi (2 r dr - dr^2) (Table I)")};
}

NormalModel::Result LumpedQuadratic::do_evaluate(const ContactState& c, StateIn, StateOut) const {
  const double dr = c.penetration, drd = c.penetration_rate;
  const double b_f = c_b_ * ContactState::area(c.radius, dr);
  Result r;
  r.force = k_f_ * dr * dr + b_f * drd;  // Eq. (8)
  r.energy = k_f_ * dr * dr * dr / 3.0;
  r.dissipation = b_f * drd * drd;
  return r;
}

}  // namespace torsim::plugins
