// Torsion model `viscous`: spin damping only, no stored strain.
//
//   M = b_ω(Δr) r_Xᵀ(ω − J_ωi q̇_i),  b_ω(Δr) = b_omega π (2 r Δr − Δr²)
//   object −M r_X, finger J_ωiᵀ M r_X; energy 0, dissipation M r_Xᵀ(ω − J_ωi q̇_i)
//
// Parameters
//   b_omega [N·m·s/(rad·m²)]  damping per contact area (the paper's 30)
#pragma once

#include <vector>

#include "torsim/params.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim::plugins {

class ViscousTorsion final : public TorsionModel {
 public:
  explicit ViscousTorsion(const ParamSet& p) : b_omega_(p.real("b_omega")) {}
  static std::vector<ParamSpec> params() {
    return {real_param("b_omega", "N*m*s/(rad*m^2)", 30, 0, 1e12,
                       "spin damping per contact area: b = b_omega * pi (2 r dr - dr^2)")};
  }

 private:
  Result do_evaluate(const ContactState& c, StateIn, StateOut) const override {
    const double spin = c.normal.dot(c.omega_object - c.omega_tip);
    const double M = b_omega_ * ContactState::area(c.radius, c.penetration) * spin;
    Result r = Result::spin(c, M);
    r.dissipation = M * spin;
    return r;
  }
  double b_omega_;
};

}  // namespace torsim::plugins
