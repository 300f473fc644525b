// Integrators on the full hand model: convergence order of the fixed-step
// methods, and the adaptive method's accuracy against a tight reference.
#include <gtest/gtest.h>

#include <sstream>

#include "support/support.hpp"

namespace torsim {
namespace {

/// The paper's hand, set moving (constraint-consistent), integrated over t_end.
Eigen::VectorXd final_state(const std::vector<std::string>& integrator, double t_end,
                            RunResult* out = nullptr) {
  std::vector<std::string> o = {"task.schedule=[]", "t_end=" + std::to_string(t_end),
                                "output.dt=" + std::to_string(t_end)};
  o.insert(o.end(), integrator.begin(), integrator.end());
  Simulation sim = test::simulation("configs/paper.yaml", o);
  Eigen::VectorXd y = test::moving_state(sim, 7);
  y.segment<12>(StateLayout::v) *= 0.1;
  Eigen::Matrix<double, 4, 12> A;
  Eigen::Vector4d b;
  sim.hand->constraints(y, A, b);
  y.segment<12>(StateLayout::v) -=
      A.transpose() * (A * A.transpose()).ldlt().solve(A * y.segment<12>(StateLayout::v));
  y(sim.hand->layout().dissipated) = 0;
  sim.y0 = y;
  RunResult r = run_simulation(sim);
  EXPECT_EQ(r.status, RunStatus::Ok) << r.status_message;
  if (out) *out = r;
  return r.final_state.head<StateLayout::base>();  // the mechanical state
}

std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

/// Replaces the integrator section: {plugin: NAME, params: {...}}.
std::string integrator(const std::string& name, const std::string& params) {
  return "integrator={plugin: " + name + ", params: {" + params + "}}";
}

double error(const Eigen::VectorXd& a, const Eigen::VectorXd& ref) {
  return (a - ref).lpNorm<Eigen::Infinity>();
}

const double kT = 0.02;
const Eigen::VectorXd& reference() {
  static const Eigen::VectorXd ref =
      final_state({integrator("dopri5", "rtol: 1e-13, atol: 1e-15")}, kT);
  return ref;
}

TEST(IntegratorOrder, HalvingTheRk4StepShrinksTheErrorSixteenfold) {
  const double h = 2e-4;
  auto rk4 = [&](double dt) {
    return error(final_state({integrator("rk4", "dt: " + num(dt))}, kT), reference());
  };
  const double e1 = rk4(h), e2 = rk4(h / 2), e3 = rk4(h / 4);
  EXPECT_NEAR(e1 / e2, 16, 4) << e1 << " " << e2;
  EXPECT_NEAR(e2 / e3, 16, 4) << e2 << " " << e3;
}

TEST(IntegratorOrder, HalvingTheEulerStepHalvesTheError) {
  const double h = 2e-5;
  auto euler = [&](double dt) {
    return error(final_state({integrator("euler", "dt: " + num(dt))}, kT), reference());
  };
  const double e1 = euler(h), e2 = euler(h / 2);
  EXPECT_NEAR(e1 / e2, 2, 0.2) << e1 << " " << e2;
}

TEST(IntegratorAccuracy, Dopri5MeetsItsToleranceAgainstATightReference) {
  for (double rtol : {1e-6, 1e-8, 1e-10}) {
    RunResult r;
    const Eigen::VectorXd y = final_state(
        {integrator("dopri5", "rtol: " + num(rtol) + ", atol: " + num(rtol * 1e-2))}, kT, &r);
    const double rel = error(y, reference()) / reference().lpNorm<Eigen::Infinity>();
    EXPECT_LT(rel, rtol) << "rtol " << rtol << ": relative error " << rel << " after "
                         << r.stats.steps << " steps";
  }
}

TEST(IntegratorAccuracy, Dopri5ReportsItsWork) {
  RunResult r;
  final_state({integrator("dopri5", "")}, kT, &r);
  EXPECT_GT(r.stats.steps, 0);
  // FSAL: six new evaluations per trial step, plus the first one.
  EXPECT_EQ(r.stats.evaluations, 6 * (r.stats.steps + r.stats.rejected) + 1);
}

}  // namespace
}  // namespace torsim
