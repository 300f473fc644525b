// The exact limit surface of a circular patch under Coulomb friction: the
// force and the spin moment the patch carries while it slips with the twist
// (sliding velocity v along ê, spin ω about the normal), from the integrals
// over the patch (docs/model.md §8.4; Goyal, Ruina & Papadopoulos 1991; for
// the uniform disk, Farkas, Bartels, Unger & Wolf, PRL 90, 248302, 2003):
//   F = μ ∫ p(ρ) û(ρ) dA,   M = μ ∫ p(ρ) (ρ × û(ρ))·n dA,
//   û = u/|u|,  u(ρ) = v ê + ω n × ρ,                               Eq. (8.9)
// for a pressure p(ρ) ∝ (1 − |ρ|²/a²)^κ over the patch |ρ| ≤ a carrying the
// normal force f: κ = 0 uniform, κ = 1/2 Hertz. By symmetry F ∥ ê. With the
// slip angle ψ = atan(v / (a ω)) ∈ [0, π/2] the surface is the curve
//   F = μ f F̂(ψ),  M = μ f a M̂(ψ),  F̂(0) = 0, M̂(0) = c, F̂(π/2) = 1, M̂(π/2) = 0,
// with c = 2/3 (uniform) or 3π/16 (Hertz). The twist (sin ψ, cos ψ) is its
// outward normal in (F/μf, M/μfa) (maximum dissipation: F̂′ sin ψ + M̂′ cos ψ = 0,
// tested), so associated flow on this surface is Coulomb's law at every point
// of the patch.
//
// The integrals are evaluated once per process and pressure, in polar
// coordinates about the instantaneous centre of rotation (where û depends on
// the angle alone and the radial integrals are closed forms), on 513 slip
// angles; between them a cubic Hermite interpolant (its error < 2e-7, tested
// against an independent quadrature).
#pragma once

#include <array>
#include <vector>

namespace torsim::plugins {

class PatchLimitSurface {
 public:
  /// The surface of pressure exponent κ: 0 (uniform) or 1/2 (Hertz); built
  /// on first use, shared, never modified. Throws for another κ.
  static const PatchLimitSurface& of(double kappa);

  /// F̂, M̂ and their derivatives in ψ at slip angle ψ ∈ [0, π/2].
  struct Point {
    double F, M, dF, dM;
  };
  Point at(double psi) const;
  /// c = M̂(0), the pure spin's moment over μ f a.
  double c() const { return M_.front(); }

  /// The integrals themselves at slip ratio ε = v/(aω) ≥ 0 (F̂, M̂), by
  /// quadrature: what the table holds at its nodes.
  static std::array<double, 2> integrals(double kappa, double eps);

  /// The friction slider on this surface, in units of μ f (force) and μ f a
  /// (moment): for the trial pair (f, m) ≥ 0 that sticks with dampers B_F
  /// (force) and B_M (moment, over a²) in series, the carried pair on the
  /// surface and the slip angle; `outside` false (and the trial kept) when
  /// it lies on or inside. beta = a² B_F / B_M.
  ///
  /// With it, the trial's switching function (tangential_model.hpp): > 0
  /// outside the surface, < 0 inside, 0 on it; continuous, of order 1 near
  /// it: m − M̂(ψ_F) for f < 1 (ψ_F where F̂ = f), m + f − 1 for f ≥ 1. A
  /// slider held (an integrator's held branch) sticking (held < 0) keeps the
  /// trial wherever it lies; held slipping (held > 0) it is returned inside
  /// the surface too, by the same flow rule run backwards (a slip of the
  /// other sign): `outside` then true but for the trial (0, 0).
  struct Return {
    bool outside = false;
    double F = 0, M = 0, psi = 0;
    double switching = 0;
  };
  Return project(double f, double m, double beta, int held = 0) const;

 private:
  explicit PatchLimitSurface(double kappa);
  /// ψ where F̂ = f (π/2 for f ≥ 1), and where M̂ = m (0 for m ≥ c).
  double psi_F(double f) const;
  double psi_M(double m) const;
  /// The carried pair on the surface for the trial (f, m): the root of the
  /// flow rule between the slip angles a and b.
  Return returned(double f, double m, double beta, double a, double b) const;
  double h_ = 0;                         ///< node spacing in ψ
  std::vector<double> F_, M_, dF_, dM_;  ///< at ψ_k = k h
};

}  // namespace torsim::plugins
