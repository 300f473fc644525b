// Integrator `euler`: explicit (forward) Euler, first order, fixed step
// (Boost.Odeint `euler`). y_{n+1} = y_n + h f(t_n, y_n).
// Parameters: dt [s].
#pragma once

#include "../fixed_step.hpp"

namespace torsim::integrators {

class Euler final
    : public FixedStep<
          odeint::euler<Vector, double, Vector, double, odeint::vector_space_algebra>> {
 public:
  explicit Euler(const ParamSet& p) : FixedStep(p) {}
};

}  // namespace torsim::integrators
