// Normal model `kelvin-voigt`: a linear spring and dashpot in parallel,
// clamped so it never pulls: f = max(0, k Δr + c Δṙ).
// Energy k Δr²/2; dissipation (f − k Δr) Δṙ ≥ 0.
//
// Parameters
//   k [N/m]    stiffness
//   c [N·s/m]  damping
// Defaults matched to the paper at f_d = 0.5 N: k = f_d/Δr_0 = 316.23 N/m
// with Δr_0 = √(f_d/k_f), c = b_f(Δr_0) = 0.14116 N·s/m.
#pragma once

#include <algorithm>
#include <vector>

#include "torsim/normal_model.hpp"
#include "torsim/params.hpp"

namespace torsim::plugins {

class KelvinVoigt final : public NormalModel {
 public:
  explicit KelvinVoigt(const ParamSet& p) : k_(p.real("k")), c_(p.real("c")) {}
  static std::vector<ParamSpec> params() {
    return {real_param("k", "N/m", 316.2277660168379, 0, 1e15,
                       "stiffness (default matched to the paper at f_d = 0.5 N)"),
            real_param("c", "N*s/m", 0.14116484235296703, 0, 1e9,
                       "damping (default: the paper's b_f at the equilibrium)")};
  }

 private:
  Result do_evaluate(const ContactState& c, StateIn, StateOut) const override {
    const double dr = std::max(c.penetration, 0.0);
    return Result::clamped(k_ * dr, c_ * c.penetration_rate, 0.5 * k_ * dr * dr,
                           c.penetration_rate);
  }
  double k_, c_;
};

}  // namespace torsim::plugins
