// Torsion model `dahl-spin`: the guide's second example, a friction model
// with its own state (docs/writing-plugins.md, "A model with its own state").
//
// Dahl's law for the spin about the contact normal r_X: a bristle strain z
// that follows the relative spin and saturates at the patch's limit moment.
//   s   = r_Xᵀ(ω − J_ωi q̇_i)               relative spin [rad/s]
//   M_c = (3π/16) μ a f_i                    the Hertzian patch's limit moment [N·m],
//                                            a = √(2 r Δr − Δr²)
//   ż   = s − min(σ0 |s| / M_c, relax_max) z     bristle strain [rad]
//   M   = σ0 z + b s                         moment about r_X [N·m]
//   object: −M r_X,  finger: J_ωiᵀ M r_X
//   energy σ0 z²/2,  dissipation σ0 min(σ0|s|/M_c, relax_max) z² + b s² ≥ 0
// The edge: while the patch slips, |z| settles at M_c/σ0 (do_state_edges),
// where the moment σ0 z is the Coulomb limit M_c. The cap relax_max keeps
// the law integrable when f_i → 0 (M_c → 0) at contact loss.
//
// Passive at every state, also past its edge (a normal force that drops
// leaves |z| > M_c/σ0): the kit's passivity check probes there. The
// textbook's bristle damping σ1 ż in M would break that (the guide shows
// what the kit reports), so b acts on s instead.
//
// Parameters
//   sigma0    [N·m/rad]    bristle stiffness
//   mu        [1]          friction coefficient of the patch
//   b         [N·m·s/rad]  viscous spin damping
//   relax_max [1/s]        cap of the relaxation rate σ0|s|/M_c
#pragma once

#include <torsim/params.hpp>
#include <torsim/torsion_model.hpp>
#include <vector>

namespace my_lab {

class DahlSpin final : public torsim::TorsionModel {
 public:
  explicit DahlSpin(const torsim::ParamSet& p);
  static std::vector<torsim::ParamSpec> params();

 private:
  int do_state_size() const override { return 1; }  // z, integrated by the core
  void do_initial_state(const torsim::ContactState&, torsim::StateOut z) const override {
    z[0] = 0;
  }
  Result do_evaluate(const torsim::ContactState& c, torsim::StateIn z,
                     torsim::StateOut zdot) const override;
  /// |z| settles at M_c/σ0 while the patch slips: the kit probes there and past it.
  void do_state_edges(const torsim::ContactState& c, torsim::StateOut edge) const override;
  /// Passive and energy-consistent (the defaults, stated for the reader).
  torsim::ModelClaims do_claims() const override {
    return {.passive = true, .conservative = true};
  }

  double limit(const torsim::ContactState& c) const;  // M_c

  double sigma0_, mu_, b_, relax_max_;
};

}  // namespace my_lab
