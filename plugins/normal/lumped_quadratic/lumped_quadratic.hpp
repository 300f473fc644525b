// Normal model `lumped-quadratic`: the lumped-parameterized soft-fingertip
// contact of Arimoto et al., as used by Tahara et al., Eq. (8):
//
//   f = k_f Δr² + b_f(Δr) Δṙ,   b_f(Δr) = c_b π (2 r Δr − Δr²)
//
// i.e. a viscosity proportional to the contact area of a sphere of radius r
// cut at depth Δr. Stored energy V = k_f Δr³ / 3 (so ∂V/∂Δr = k_f Δr²);
// dissipation b_f Δṙ².
//
// Parameters
//   k_f  [N/m²]     stiffness, Table I: 2.0e5
//   c_b  [N·s/m³]   viscosity per unit contact area, Table I: 1000
#pragma once

#include <vector>

#include "torsim/normal_model.hpp"
#include "torsim/params.hpp"

namespace torsim::plugins {

class LumpedQuadratic final : public NormalModel {
 public:
  explicit LumpedQuadratic(const ParamSet& p);
  static std::vector<ParamSpec> params();

 private:
  Result do_evaluate(const ContactState& c, StateIn z, StateOut zdot) const override;
  double k_f_, c_b_;
};

}  // namespace torsim::plugins
