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
// J = ∂f/∂y by forward differences of the right-hand side, column by column
// (n evaluations per step, counted in the statistics), h_j = √ε max(|y_j|, 1e-3);
// ∂f/∂t likewise (the system is autonomous except along a setpoint ramp).
// Step control: err = max_i |e_i| / (atol + rtol max(|y_i|, |y_i,new|)),
// h ← h · clamp(0.9 err^(−1/4), 0.2, 5) (no growth right after a rejection).
// Parameters: rtol [1], atol [state units], dt_initial, dt_max, dt_min [s].
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "torsim/integrator.hpp"
#include "torsim/params.hpp"

namespace torsim::integrators {

class Rodas final : public Integrator {
 public:
  explicit Rodas(const ParamSet& p);
  static std::vector<ParamSpec> params();

 private:
  Outcome do_advance(OdeProblem& p, double& t, Eigen::VectorXd& y, double t_end) override;
  /// One trial step from (t, y) of size h: ynew and the error estimate.
  void step(OdeProblem& p, double t, const Eigen::VectorXd& y, double h);
  void resize(Eigen::Index n);

  double rtol_, atol_, dt_max_, dt_min_, dt_;
  Eigen::MatrixXd J_, W_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::VectorXd f0_, ft_, fx_, tmp_, ynew_, err_;
  std::array<Eigen::VectorXd, 6> g_;
};

}  // namespace torsim::integrators
