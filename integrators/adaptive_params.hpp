// The parameters every adaptive integrator declares (dopri5, rodas).
#pragma once

#include <vector>

#include "torsim/params.hpp"

namespace torsim::integrators {

/// rtol, atol, dt_initial, dt_max, dt_min with the given defaults.
inline std::vector<ParamSpec> adaptive_params(double rtol, double atol, double dt_max = 1e-2) {
  return {real_param("rtol", "1", rtol, 1e-15, 1, "relative error tolerance per step"),
          real_param("atol", "state units", atol, 0, 1, "absolute error tolerance per step"),
          real_param("dt_initial", "s", 1e-5, 1e-12, 1, "first trial step"),
          real_param("dt_max", "s", dt_max, 1e-12, 10, "largest step"),
          real_param("dt_min", "s", 1e-12, 0, 1, "smallest step before the run is failed")};
}

}  // namespace torsim::integrators
