// Torsion model `coulomb-patch`: torsional (spin) Coulomb friction of the
// contact patch, regularized near zero spin.
//
//   s = r_Xᵀ(ω − J_ωi q̇_i)            relative spin [rad/s]
//   M = M_max tanh(s / ε),  M_max = c_p μ a f_i   (patch_friction.hpp)
//   object −M r_X, finger J_ωiᵀ M r_X; no stored energy, dissipation M s ≥ 0
// |M| ≤ M_max always. References: the 3π/16 patch law of Gazebo/ODE's
// torsional friction, MuJoCo's condim-4 torsional friction, Xydas & Kao
// (1999) for the power-law radius.
//
// Parameters: mu [1], epsilon [rad/s], pressure, radius_law,
// radius_coefficient [m/N^γ], radius_exponent [1].
#pragma once

#include <cmath>
#include <vector>

#include "patch_friction.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim::plugins {

class CoulombPatch final : public TorsionModel {
 public:
  explicit CoulombPatch(const ParamSet& p)
      : patch_(p), mu_(p.real("mu")), eps_(p.real("epsilon")) {}
  static std::vector<ParamSpec> params() {
    std::vector<ParamSpec> v = {real_param("mu", "1", 1.0, 0, 100, "friction coefficient"),
                                real_param("epsilon", "rad/s", 0.1, 1e-9, 1e3,
                                           "regularization: M = M_max tanh(spin / epsilon)")};
    for (ParamSpec& s : PatchFriction::params()) v.push_back(std::move(s));
    return v;
  }

 private:
  Result do_evaluate(const ContactState& c, StateIn, StateOut) const override {
    const double spin = c.normal.dot(c.omega_object - c.omega_tip);
    const double M = mu_ * patch_.limit_per_mu(c) * std::tanh(spin / eps_);
    Result r = Result::spin(c, M);
    r.dissipation = M * spin;
    return r;
  }
  PatchFriction patch_;
  double mu_, eps_;
};

}  // namespace torsim::plugins
