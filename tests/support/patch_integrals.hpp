// The friction a slipping circular patch carries, by its definition: the
// integrals of Coulomb friction over the patch, F̂ = ∫ p û_x dA and
// M̂ = ∫ p (ρ × û)·n dA over ∫ p dA, for the twist (ε, 1) (sliding ε a ω along
// x, spinning ω; a = 1), û the direction of u = (ε − y, x), the pressure
// p ∝ (1 − r²)^κ. A brute-force quadrature, independent of the plugin's
// table (plugins/tangential/elasto_plastic/limit_surface.hpp): polar
// coordinates about the patch's centre, r = sin t (so that Hertz's √(1 − r²)
// = cos t is smooth), the midpoint rule in t and θ. Its error is second
// order (the slip's direction jumps at the centre of rotation).
#pragma once

#include <array>
#include <cmath>

namespace torsim::test {

inline std::array<double, 2> patch_integrals(double kappa, double eps, int nt, int nth) {
  constexpr double kPi = 3.14159265358979323846;
  double F = 0, M = 0, W = 0;
  for (int i = 0; i < nt; ++i) {
    const double t = (i + 0.5) * (kPi / 2) / nt, r = std::sin(t);
    const double w = std::pow(std::cos(t), 2 * kappa) * r * std::cos(t);  // p r dr/dt
    for (int j = 0; j < nth; ++j) {
      const double th = (j + 0.5) * 2 * kPi / nth, x = r * std::cos(th), y = r * std::sin(th);
      const double ux = eps - y, uy = x, un = std::hypot(ux, uy);
      W += w;
      if (un == 0) continue;
      F += w * ux / un;
      M += w * (x * uy - y * ux) / un;
    }
  }
  return {F / W, M / W};
}

}  // namespace torsim::test
