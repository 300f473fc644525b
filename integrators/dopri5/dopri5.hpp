// Integrator `dopri5`: Dormand–Prince 5(4), adaptive, with first-same-as-last
// reuse of the derivative (Boost.Odeint `runge_kutta_dopri5` under
// `controlled_runge_kutta`). Step accepted when
//   max_i |err_i| / (atol + rtol |y_i|) ≤ 1   (Odeint's default error checker).
// Parameters: rtol [1], atol [state units], dt_initial, dt_max, dt_min [s].
#pragma once

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>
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
  using Stepper = boost::numeric::odeint::runge_kutta_dopri5<
      Vector, double, Vector, double, boost::numeric::odeint::vector_space_algebra>;
  using Controlled = boost::numeric::odeint::controlled_runge_kutta<Stepper>;

  Outcome do_advance(OdeProblem& p, double& t, Vector& y, double t_end) override;
  void do_restart() override { have_derivative_ = false; }

  double dt_max_, dt_min_, dt_;
  Controlled controlled_;
  Vector dydt_;
  bool have_derivative_ = false;
};

}  // namespace torsim::integrators
