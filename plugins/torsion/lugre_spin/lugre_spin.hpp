// Torsion model `lugre-spin`: a bristle (LuGre) model of the spin about the
// contact normal, whose strain cannot drift without bound.
//
//   s = r_Xᵀ(ω − J_ωi q̇_i)                            relative spin [rad/s]
//   ż = s − σ0 |s| z / g(s)                            bristle strain z [rad]
//   g(s) = M_c + (M_s − M_c) exp(−(s/v_s)²)            Stribeck curve [N·m]
//   M_c = c_p μ a f_i,  M_s = c_p μ_s a f_i             patch limits (patch_friction.hpp)
//   M = σ0 z + b s                                     torque about r_X [N·m]
//   object −M r_X, finger J_ωiᵀ M r_X
//   energy σ0 z²/2; dissipation σ0² |s| z²/g + b s² ≥ 0
// σ0 is the paper's k_ω (area-scaled as there), b the paper's b_ω on the
// spin. Since |z| ≤ max g / σ0 once reached, the stored energy is bounded by
// M_s²/(2σ0); with large limits (μ → ∞) ż = s and the model is `spin-only`.
// As f_i → 0 the limits vanish and the relaxation rate σ0|s|/g grows
// without bound (the strain is released at once); it is capped at
// relax_max [1/s] so the model stays integrable by explicit methods near
// contact loss (above the cap the strain decays at that rate instead).
// The LuGre bristle damping σ1 ż is left out: with it the model is not
// passive in general (Barabanov & Ortega, 2000); b acts on s instead.
// Reference: Canudas de Wit et al. (1995) for LuGre.
//
// Parameters: k_omega, k_omega_scaling, b_omega (as `paper`), mu, mu_s [1],
// v_s [rad/s], relax_max [1/s], pressure, radius_law, radius_coefficient,
// radius_exponent.
#pragma once

#include <vector>

#include "../coulomb_patch/patch_friction.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim::plugins {

class LugreSpin final : public TorsionModel {
 public:
  explicit LugreSpin(const ParamSet& p);
  static std::vector<ParamSpec> params();

 private:
  int do_state_size() const override { return 1; }
  void do_initial_state(const ContactState&, StateOut z) const override { z[0] = 0; }
  Result do_evaluate(const ContactState& c, StateIn z, StateOut zdot) const override;
  /// |z| settles at g/σ0 ≤ M_s/σ0 while the patch slips.
  void do_state_edges(const ContactState& c, StateOut edge) const override;
  double sigma0(const ContactState& c) const;

  PatchFriction patch_;
  double k_omega_, b_omega_, mu_, mu_s_, v_s_, relax_max_;
  bool area_scaled_;
};

}  // namespace torsim::plugins
