// Integrator `rk4`: the classic four-stage Runge–Kutta method, fourth order,
// fixed step (Boost.Odeint `runge_kutta4`). Parameters: dt [s].
// On the paper's model its stability limit is dt ≈ 1.6e-4 s (a mode near
// 1e4 1/s: the object's spin about the face normal against b_ω).
#pragma once

#include "../fixed_step.hpp"

namespace torsim::integrators {

class Rk4 final
    : public FixedStep<
          odeint::runge_kutta4<Vector, double, Vector, double, odeint::vector_space_algebra>> {
 public:
  explicit Rk4(const ParamSet& p) : FixedStep(p) {}
};

}  // namespace torsim::integrators
