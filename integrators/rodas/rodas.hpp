// Integrator `rodas`: a linearly implicit Rosenbrock method for stiff
// regimes (large k_ω, stiff normal laws, regularized friction), where the
// explicit methods are stability-limited.
//
// RODAS (Hairer & Wanner, Solving ODEs II, §VI.4): six stages, order 4 with
// an embedded order-3 estimate, stiffly accurate and L-stable; the same
// coefficients as Boost.Odeint's `rosenbrock4`, whose ublas state types do
// not compile under C++20 with Boost 1.74 — hence this Eigen implementation.
// Each stage solves (I/(γh) − J) g_i = f(y + Σ a_ij g_j) + Σ c_ij g_j / h + h d_i ∂f/∂t,
// with one LU factorization per step.
//
// J = ∂f/∂y and ∂f/∂t by forward differences at every accepted step, kept
// for the retries of a rejected one; dense output and step control as in
// linearly_implicit.hpp (error exponent 1/4).
// Parameters: rtol [1], atol [state units], dt_initial, dt_max, dt_min [s].
#pragma once

#include <Eigen/Dense>
#include <array>
#include <vector>

#include "../linearly_implicit.hpp"

namespace torsim::integrators {

class Rodas final : public LinearlyImplicit {
 public:
  explicit Rodas(const ParamSet& p);
  static std::vector<ParamSpec> params();

 private:
  void trial(OdeProblem& p, double t, const Eigen::VectorXd& y, double h) override;
  const char* name() const override { return "rodas"; }
  std::array<Eigen::VectorXd, 6> g_;
};

}  // namespace torsim::integrators
