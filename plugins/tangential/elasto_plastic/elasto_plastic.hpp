// Tangential model `elasto-plastic`: a soft fingertip's patch that sticks and
// slides, as elastic elements with dampers in series with sliders
// (docs/model.md §8).
//
// States per contact: the bristle (shear) deflection z = (z_Y, z_Z) [m] along
// the Pfaffian rows. The torsion model's strain is the patch's rotational
// elastic element (in series: TorsionModel::patch_strain and relieve).
// Inputs: v = A_i v (ContactState::slip_velocity), ω_rel = ω − J_ωi q̇_i, the
// strain's elastic moment M_e, stiffness k_φ and damping b_φ, μ, c, the patch
// radius a and the normal force f.
//
// Each elastic element has its damper in parallel, and the pair in series
// with a slider (a Kelvin–Voigt element and a Coulomb slider, LuGre's σ₁ż
// pattern): what the patch carries is the pair's wrench
//   F = k_t z + b_t ż,          ż = v − ż_p          (force, along the rows)
//   W = M_e + b_φ (ω_rel − σ)                       (moment, inertial frame)
// with the slips ż_p (the slider's sliding velocity) and σ (the object turning
// relative to the patch). The sliders:
//   friction  (F, W_n = r_Xᵀ W) on the limit surface g(F, W_n) ≤ 1:
//             limit_surface: ellipse, (|F|/μf)² + (W_n/(cμfa))² ≤ 1 (Howe &
//             Cutkosky; Goyal, Ruina & Papadopoulos), or exact, the patch's
//             own integrals for its pressure (limit_surface.hpp), about 6 %
//             inside the ellipse between the pure motions; associated flow
//             (ż_p, σ_n) = λ (∂g/∂F, ∂g/∂W_n), λ ≥ 0 (on the exact surface:
//             Coulomb's law at every point of the patch);
//   rolling   the in-plane part W_t ≤ R = ρ f a (the centre of pressure inside
//             the patch: ρ = rolling_arm ≤ 1), σ_t parallel to W_t.
// Apart, because the in-plane moment is carried by the normal pressure moving
// its centre, not by friction: its bound holds at any μ (docs/model.md §8).
// The sliders are rate-independent and the dampers make each slip an
// algebraic function of the state: where the trial wrench (no slip) lies
// outside its surface, λ is the root of g(F(λ), W_n(λ)) = 1 (one scalar
// equation, its left side decreasing in λ: Newton from 0), and W_t is the
// trial one brought back radially to R. So the carried wrench is on or inside
// its surfaces at every instant, whatever f, a and the frame do; the
// dampers pass nothing beyond them, and while the patch slides steadily
// (ż = 0) nothing at all. Dampers below min_relaxation · stiffness are raised
// to it (a slider in series with a spring alone has no such root).
//   energy  k_t |z|²/2 (the strain's is the torsion model's)
//   dissipation  F·ż_p + W·σ + b_t |ż|² + b_φ |ω_rel − σ|² ≥ 0
// As k_t → ∞ and μ → ∞ the model tends to `rolling` (tested). A disk that
// slides and spins at once stops both at the same instant (Farkas et al.,
// PRL 90, 248302, 2003; tested on a free disk).
//
// Switches: the friction slider (g = √(Σ (W*_j/limit_j)²) − 1, on the
// ellipse) and the rolling slider (g = |W*_t|/R − 1), both of the trial
// wrench. Held sliding inside its surface, the friction pair takes the
// root λ < 0 of the same equation, and the rolling slider brings W_t to R
// from within: the branches continued smoothly. On the exact surface the
// friction pair's switching function is the trial's m − M̂(ψ_F) and, held
// slipping inside, the flow rule returns the trial to the surface from
// within (PatchLimitSurface::project with held > 0).
//
// Parameters: stiffness k_t [N/m] (or stiffness_law: mindlin, from the normal
// law), damping b_t [N·s/m], min_relaxation [s], rolling_arm ρ [1], preload
// (rolling: z(0) = λ_i(0)/k_t, so the object does not sag at the start).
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
  int do_state_size() const override { return 2; }
  int do_switches() const override { return 2; }
  void do_initial_state(const ContactState& c, StateOut z) const override;
  Result do_evaluate(const ContactState& c, StateIn z, StateOut zdot) const override;
  /// The bristle's deflection at the edge of the limit surface, μ f / k_t.
  void do_state_edges(const ContactState& c, StateOut edge) const override;
  /// k_t at contact c: the parameter, or Mindlin's from the patch's elastic constants.
  double stiffness(const ContactState& c) const;

  double k_, b_, tau_, rho_;
  bool preload_, mindlin_, exact_;
};

}  // namespace torsim::plugins
