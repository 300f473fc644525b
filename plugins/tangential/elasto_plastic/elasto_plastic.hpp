// Tangential model `elasto-plastic`: a soft fingertip's patch that sticks,
// creeps and slides, coupling sliding and spinning through the soft-finger
// limit surface (docs/model.md §8).
//
// States per contact: the bristle (shear) deflection z = (z_Y, z_Z) [m] along
// the Pfaffian rows, and the patch's accumulated spin slip φ [rad].
// Inputs: v = A_i v (relative sliding velocity, ContactState::slip_velocity),
// s = r_Xᵀ(ω − J_ωi q̇_i), the torsion model's elastic spin moment M_s and
// stiffness k_φ (the strain is in series with the patch, torsion_model.hpp),
// μ, c and the patch radius a from contact.friction.
//
//   friction pair    W = (F_e, M_s),  F_e = k_t z                     [N, N·m]
//   limit surface    η = N W,  N = diag(1/μf, 1/μf, 1/(c μ f a)),  |η| ≤ 1
//   flow (associated, normal to the ellipse in W):
//     ż = v − λ̇ N η_F,   σ = φ̇ = λ̇ N η_M                              (1)
//     λ̇ = [α(|η|) ⟨ηᵀ N K u⟩₊ + κ ⟨|η| − 1⟩₊ |η|] / (ηᵀ N K N η)      (2)
//   with u = (v, s), K = diag(k_t, k_t, k_φ) and the Dupont et al. (2002)
//   elasto-plastic transition α = 0 for |η| ≤ η_ba (pure stick: no drift under
//   small oscillating loads), ½(1 + sin(π(|η| − (1 + η_ba)/2)/(1 − η_ba)))
//   up to |η| = 1, and 1 on the surface, where (2) is the consistency
//   condition d|η|/dt = 0 of rate-independent plasticity: the pair slides
//   along the surface and never leaves it while f, a are constant. When the
//   surface shrinks (f falling) κ returns the pair to it: d|η|/dt = −κ(|η| − 1).
//   force on the bodies   F_t = F_e + b_t v   (−A_iᵀ F_t, as λ_i for rolling)
//   energy   k_t |z|²/2;   dissipation  λ̇ |η|² + b_t |v|²  (λ̇ |η|² = F_e·ẇ + M_s σ ≥ 0)
// The viscous b_t is the tip's shear damping, in parallel with the patch
// like the torsion model's b_ω: it is not part of the friction pair.
// As k_t → ∞ and μ → ∞ the model tends to `rolling` (tested).
// The sliding and spinning share one friction budget: a disk that slides and
// spins at once stops both at the same instant (Farkas et al., PRL 90,
// 248302, 2003; tested on a free disk).
// References: Dupont, Hayward, Armstrong & Altpeter, IEEE TAC 47 (2002);
// Howe & Cutkosky (1996), Goyal, Ruina & Papadopoulos (1991) for the limit surface.
//
// Parameters: stiffness k_t [N/m], damping b_t [N·s/m], breakaway η_ba [1],
// return_rate κ [1/s], preload (rolling: z(0) = λ_i(0)/k_t, so the object
// does not sag at the start; none: z(0) = 0).
#pragma once

#include <vector>

#include "torsim/params.hpp"
#include "torsim/tangential_model.hpp"

namespace torsim::plugins {

class ElastoPlastic final : public TangentialModel {
 public:
  explicit ElastoPlastic(const ParamSet& p);
  static std::vector<ParamSpec> params();

 private:
  int do_state_size() const override { return 3; }
  void do_initial_state(const ContactState& c, StateOut z) const override;
  Result do_evaluate(const ContactState& c, StateIn z, StateOut zdot) const override;

  /// k_t at contact c: the parameter, or Mindlin's from the patch's elastic constants.
  double stiffness(const ContactState& c) const;

  double k_, b_, breakaway_, kappa_;
  bool preload_, mindlin_;
};

}  // namespace torsim::plugins
