// Normal model `hunt-crossley`: f = max(0, k Δr^n (1 + (3/2) α Δṙ))
// (Hunt & Crossley, 1975). Energy k Δr^{n+1}/(n+1); dissipation
// (f − k Δr^n) Δṙ ≥ 0.
//
// Parameters
//   k     [N/m^n]  stiffness
//   n     [1]      exponent (3/2: Hertz)
//   alpha [s/m]    damping
// Defaults matched to the paper at f_d = 0.5 N (n = 3/2): k = f_d/Δr_0^n =
// 7952.7 N/m^1.5 with Δr_0 = √(f_d/k_f), α = b_f(Δr_0)/(1.5 f_d) = 0.1882 s/m.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "torsim/normal_model.hpp"
#include "torsim/params.hpp"

namespace torsim::plugins {

class HuntCrossley final : public NormalModel {
 public:
  explicit HuntCrossley(const ParamSet& p)
      : k_(p.real("k")), n_(p.real("n")), alpha_(p.real("alpha")) {}
  static std::vector<ParamSpec> params() {
    return {real_param("k", "N/m^n", 7952.707287670507, 0, 1e15,
                       "stiffness (default matched to the paper at f_d = 0.5 N, n = 1.5)"),
            real_param("n", "1", 1.5, 1, 3, "exponent of the penetration"),
            real_param("alpha", "s/m", 0.18821978980395604, 0, 1e6, "Hunt-Crossley damping")};
  }

 private:
  Result do_evaluate(const ContactState& c, StateIn, StateOut) const override {
    const double dr = std::max(c.penetration, 0.0);
    const double el = k_ * std::pow(dr, n_);
    return Result::clamped(el, el * 1.5 * alpha_ * c.penetration_rate, el * dr / (n_ + 1),
                           c.penetration_rate);
  }
  double k_, n_, alpha_;
};

}  // namespace torsim::plugins
