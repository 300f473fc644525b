// Normal model `hertz`: Hertz contact of a sphere of radius r on a plane,
// with optional Hunt–Crossley damping, clamped so it never pulls.
//
//   f = max(0, K Δr^{3/2} (1 + (3/2) α Δṙ)),  K = (4/3) E* √r
//   energy (2/5) K Δr^{5/2}; dissipation (f − K Δr^{3/2}) Δṙ ≥ 0
//
// Parameters
//   E_star [Pa]  effective modulus E* = E/(1 − ν²) against a rigid face
//   alpha  [s/m] Hunt–Crossley damping (0: elastic)
// Defaults are matched to the paper at f_d = 0.5 N: the same equilibrium
// penetration Δr_0 = √(f_d/k_f) = 1.5811 mm, E* = 3 f_d / (4 √r Δr_0^{3/2})
// = 48700 Pa, and α = b_f(Δr_0)/(1.5 f_d) = 0.1882 s/m (the paper's
// viscosity at Δr_0).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "torsim/normal_model.hpp"
#include "torsim/params.hpp"

namespace torsim::plugins {

class Hertz final : public NormalModel {
 public:
  explicit Hertz(const ParamSet& p) : E_(p.real("E_star")), alpha_(p.real("alpha")) {}
  static std::vector<ParamSpec> params() {
    return {real_param("E_star", "Pa", 48700.187321264835, 0, 1e13,
                       "effective modulus E* (default matched to the paper at f_d = 0.5 N)"),
            real_param("alpha", "s/m", 0.18821978980395604, 0, 1e6,
                       "Hunt-Crossley damping (default: the paper's b_f at the equilibrium)")};
  }

 private:
  Result do_evaluate(const ContactState& c, StateIn, StateOut) const override {
    const double dr = std::max(c.penetration, 0.0);
    const double K = 4.0 / 3.0 * E_ * std::sqrt(c.radius);
    const double el = K * dr * std::sqrt(dr);
    return Result::clamped(el, el * 1.5 * alpha_ * c.penetration_rate, 0.4 * el * dr,
                           c.penetration_rate);
  }
  double E_, alpha_;
};

}  // namespace torsim::plugins
