// Integrator `dopri5`: Dormand–Prince 5(4), adaptive, with first-same-as-last
// reuse of the derivative (Boost.Odeint `runge_kutta_dopri5` under
// `controlled_runge_kutta`). Step accepted when
//   max_i |err_i| / (atol + rtol |y_i|) ≤ 1   (Odeint's default error checker).
// The step size follows a PI controller (Gustafsson; Hairer & Wanner, Solving
// ODEs II, IV.2, as in Hairer's DOPRI5 code): h ← h · 0.9 · err^(−α) · err_prev^β
// with α = 0.2 − 0.75 β, β = 0.04, the factor in [0.2, 10], and no growth
// right after a rejection; a trial step with a non-finite error estimate is
// rejected (the Checker below). On this model the step is limited by stability
// (a mode near 1e4 1/s); the integral controller alone oscillates across the
// stability boundary and rejects about one step in four, the PI controller
// damps that.
// Parameters: rtol [1], atol [state units], dt_initial, dt_max, dt_min [s].
#pragma once

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>
#include <cmath>
#include <vector>

#include "torsim/integrator.hpp"
#include "torsim/params.hpp"

namespace torsim::integrators {

class Dopri5 final : public Integrator {
 public:
  explicit Dopri5(const ParamSet& p);
  static std::vector<ParamSpec> params();

 private:
  using Vector = Eigen::VectorXd;
  using Stepper =
      boost::numeric::odeint::runge_kutta_dopri5<Vector, double, Vector, double,
                                                 boost::numeric::odeint::vector_space_algebra>;
  /// PI step-size control, in Odeint's StepAdjuster interface.
  class PiAdjuster {
   public:
    double decrease_step(double dt, double error, int) {
      rejected_ = true;
      return dt * std::max(0.2, 0.9 * std::pow(error, -kAlpha));
    }
    double increase_step(double dt, double error, int) {
      error = std::max(error, 1e-10);
      double f = 0.9 * std::pow(error, -kAlpha) * std::pow(previous_, kBeta);
      f = std::clamp(f, 0.2, 10.0);
      if (rejected_) f = std::min(f, 1.0);
      rejected_ = false;
      previous_ = std::max(error, 1e-4);
      return dt * f;
    }
    bool check_step_size_limit(double) { return true; }
    double get_max_dt() { return 0; }

   private:
    static constexpr double kBeta = 0.04, kAlpha = 0.2 - 0.75 * kBeta;
    double previous_ = 1e-4;
    bool rejected_ = false;
  };
  using BaseChecker =
      boost::numeric::odeint::default_error_checker<double,
                                                    boost::numeric::odeint::vector_space_algebra,
                                                    boost::numeric::odeint::default_operations>;
  /// Odeint's error checker, except that a non-finite error estimate rejects
  /// the step: its max-norm drops a NaN, which would accept it. Every stage
  /// enters dopri5's estimate (the FSAL one too), so a finite estimate means a
  /// finite new state and derivative.
  class Checker : public BaseChecker {
   public:
    using BaseChecker::BaseChecker;
    template <class State, class Deriv, class Err, class Time>
    double error(algebra_type& a, const State& x_old, const Deriv& dxdt_old, Err& x_err,
                 Time dt) const {
      const bool finite = x_err.allFinite();
      const double e = BaseChecker::error(a, x_old, dxdt_old, x_err, dt);
      return finite && std::isfinite(e) ? e : 1e10;
    }
  };
  using Controlled = boost::numeric::odeint::controlled_runge_kutta<Stepper, Checker, PiAdjuster>;

  Outcome do_advance(OdeProblem& p, double& t, Vector& y, double t_end) override;
  void do_restart() override { have_derivative_ = false; }

  double dt_max_, dt_min_, dt_;
  double atol_, rtol_;
  Controlled controlled_;
  Vector dydt_;
  bool have_derivative_ = false;
  Eigen::Index size_ = -1;  ///< the state size controlled_'s buffers were made for
};

}  // namespace torsim::integrators
