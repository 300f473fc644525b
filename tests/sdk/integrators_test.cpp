// Integrators on the full hand model: convergence order of the fixed-step
// methods, the adaptive methods' accuracy against a tight reference, dense
// output between steps, and what the implicit methods buy in stiff regimes.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "support/support.hpp"
#include "torsim/testing/integrator_checks.hpp"

namespace torsim {
namespace {

/// A moving state (velocities scaled by 0.1) projected onto the rolling constraints A v = 0.
Eigen::VectorXd consistent_moving_state(const Simulation& sim, unsigned seed) {
  Eigen::VectorXd y = test::moving_state(sim, seed);
  y.segment<12>(StateLayout::v) *= 0.1;
  Eigen::Matrix<double, 4, 12> A;
  Eigen::Vector4d b;
  sim.hand->constraints(y, A, b);
  y.segment<12>(StateLayout::v) -=
      A.transpose() * (A * A.transpose()).ldlt().solve(A * y.segment<12>(StateLayout::v));
  return y;
}

/// The paper's hand, set moving (constraint-consistent), integrated over t_end.
Eigen::VectorXd final_state(const std::vector<std::string>& integrator, double t_end,
                            RunResult* out = nullptr) {
  std::vector<std::string> o = {"task.schedule=[]", "t_end=" + std::to_string(t_end),
                                "output.dt=" + std::to_string(t_end)};
  o.insert(o.end(), integrator.begin(), integrator.end());
  Simulation sim = test::simulation("configs/paper-reference.yaml", o);
  Eigen::VectorXd y = consistent_moving_state(sim, 7);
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

TEST(IntegratorAccuracy, ImplicitMethodsMeetTheirToleranceAgainstATightReference) {
  for (const char* name : {"rodas", "radau5"}) {
    for (double rtol : {1e-5, 1e-7, 1e-9}) {
      RunResult r;
      const Eigen::VectorXd y = final_state(
          {integrator(name, "rtol: " + num(rtol) + ", atol: " + num(rtol * 1e-2))}, kT, &r);
      const double rel = error(y, reference()) / reference().lpNorm<Eigen::Infinity>();
      EXPECT_LT(rel, rtol) << name << " rtol " << rtol << ": relative error " << rel << " after "
                           << r.stats.steps << " steps";
    }
  }
}

std::shared_ptr<Integrator> make_integrator(const std::string& name,
                                            const std::map<std::string, double>& values) {
  ParamSet p = default_params(test::registry().find(PluginKind::Integrator, name).params);
  for (const auto& [k, v] : values) p.set(k, v);
  return test::registry().create_as<Integrator>(PluginKind::Integrator, name, p);
}

TEST(IntegratorAccuracy, ImplicitMethodsFollowATimeDependentRightHandSide) {
  // Caught rodas' ∂f/∂t weight d4 with the wrong sign (as in Boost 1.74's
  // rosenbrock4): the error then stalled near 1e-6 whatever the tolerance.
  for (const char* name : {"rodas", "radau5"}) {
    auto error_at = [&](double rtol) {
      auto integ = make_integrator(name, {{"rtol", rtol}, {"atol", rtol}, {"dt_max", 1.0}});
      testing::detail::Forced p;
      Eigen::VectorXd y(1);
      y << 1;
      double t = 0;
      EXPECT_EQ(integ->advance(p, t, y, 10.0), Integrator::Outcome::Reached);
      return std::abs(y(0) - (std::sin(10.0) + std::exp(-500.0)));
    };
    const double e6 = error_at(1e-6), e9 = error_at(1e-9);
    EXPECT_LT(e6, 1e-5) << name;
    // Tolerance proportionality: 1000x tighter, at least 100x more accurate.
    EXPECT_LT(e9, e6 / 100) << name << ": " << e6 << " then " << e9;
  }
}

TEST(IntegratorKit, EveryInTreeIntegratorPassesTheTestKit) {
  struct Case {
    const char* name;
    std::map<std::string, double> params;
    double accuracy;
    bool adaptive;
  };
  const Case cases[] = {{"euler", {{"dt", 1e-5}}, 1e-4, false},
                        {"rk4", {{"dt", 1e-3}}, 1e-9, false},
                        {"dopri5", {{"rtol", 1e-8}, {"atol", 1e-10}}, 1e-6, true},
                        {"rodas", {{"rtol", 1e-8}, {"atol", 1e-8}, {"dt_max", 1.0}}, 1e-6, true},
                        {"radau5", {{"rtol", 1e-8}, {"atol", 1e-8}, {"dt_max", 1.0}}, 1e-6, true}};
  for (const Case& c : cases) {
    auto integ = make_integrator(c.name, c.params);
    EXPECT_TRUE(testing::check_integrator(*integ, {.accuracy = c.accuracy, .adaptive = c.adaptive, .only = {}})) << c.name;
  }
}

TEST(IntegratorInterface, AdvanceRefusesToGoBackInTimeOrToReportThePast) {
  auto integ = make_integrator("radau5", {});
  testing::detail::Oscillator p;
  Eigen::VectorXd y(2);
  y << 1, 0;
  double t = 1;
  EXPECT_THROW(integ->advance(p, t, y, 0.5), Error);
  testing::detail::CosineGrid grid(2.0);  // its first time, 1 ms, is behind t = 1
  EXPECT_THROW(integ->advance(p, t, y, 2.0, grid), Error);
  EXPECT_EQ(t, 1);
}

TEST(IntegratorKit, RejectsAnIntegratorLessAccurateThanClaimed) {
  auto euler = make_integrator("euler", {{"dt", 1e-3}});  // error ~3e-3 over one period
  const ::testing::AssertionResult r = testing::check_integrator(*euler, {.accuracy = 1e-4, .adaptive = true, .only = {}});
  EXPECT_FALSE(r);
  EXPECT_NE(std::string(r.message()).find("oscillator_accuracy: "), std::string::npos)
      << r.message();
}

TEST(DenseOutput, ImplicitMethodsInterpolateBetweenLongStepsToTheirTolerance) {
  for (const char* name : {"rodas", "radau5"}) {
    for (double rtol : {1e-5, 1e-8}) {
      auto integ = make_integrator(name, {{"rtol", rtol}, {"atol", rtol}, {"dt_max", 1.0}});
      testing::detail::Oscillator p;
      testing::detail::CosineGrid grid(2 * M_PI);
      Eigen::VectorXd y(2);
      y << 1, 0;
      double t = 0;
      ASSERT_EQ(integ->advance(p, t, y, 2 * M_PI, grid), Integrator::Outcome::Reached);
      EXPECT_EQ(grid.reported(), 6283);  // every grid time ≤ 2π
      // Steps far longer than the grid, and samples between them as accurate
      // as the steps' own tolerance.
      EXPECT_LT(integ->stats().steps * 10, grid.reported()) << name;
      EXPECT_LT(grid.max_error, 10 * rtol) << name << " rtol " << rtol;
      EXPECT_NEAR(y(0), 1, 10 * rtol) << name;
    }
  }
}

/// The paper run with overrides and one integrator ("integrator=..." text).
RunResult paper_run(std::vector<std::string> overrides, const std::string& integ) {
  overrides.push_back(integ);
  Simulation sim = test::simulation("configs/paper-reference.yaml", overrides);
  return run_simulation(sim);
}

/// Relative max-norm distance of two runs' final mechanical states.
double final_distance(const RunResult& r, const RunResult& ref) {
  const Eigen::VectorXd d = (r.final_state - ref.final_state).head<StateLayout::base>();
  return d.lpNorm<Eigen::Infinity>() /
         ref.final_state.head<StateLayout::base>().lpNorm<Eigen::Infinity>();
}

TEST(DenseOutput, OnThePaperRunTheOutputGridDoesNotLimitTheStep) {
  // Two setpoint steps inside the window: samples at and after each breakpoint
  // carry the new setpoint, as with a method that steps to every output time.
  const std::vector<std::string> o = {"t_end=1.5",
                                      "task.schedule=[{t: 0.5, position_offset: "
                                      "[0.002, 0.004, 0]}, {t: 1.0, attitude: 0.05}]"};
  const RunResult ref = paper_run(o, integrator("dopri5", "rtol: 1e-11, atol: 1e-13"));
  const RunResult r = paper_run(o, integrator("radau5", "rtol: 1e-6, atol: 1e-9"));
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  ASSERT_EQ(r.samples.size(), ref.samples.size());
  EXPECT_GT(r.stats.max_dt, 10 * 1e-3);
  EXPECT_LT(r.stats.steps, static_cast<long>(r.samples.size()));  // fewer steps than samples
  double err = 0, scale = 0;
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    ASSERT_EQ(r.time[k], ref.time[k]);
    ASSERT_EQ(r.samples[k].setpoint.position, ref.samples[k].setpoint.position) << r.time[k];
    ASSERT_EQ(r.samples[k].setpoint.attitude, ref.samples[k].setpoint.attitude) << r.time[k];
    for (int i = 0; i < 2; ++i) {
      err = std::max(err, (r.samples[k].q[i] - ref.samples[k].q[i]).lpNorm<Eigen::Infinity>());
      scale = std::max(scale, ref.samples[k].q[i].lpNorm<Eigen::Infinity>());
    }
  }
  EXPECT_LT(err / scale, 1e-6) << "joint angles between steps, relative";
}

TEST(DenseOutput, ARunThatLosesContactKeepsOnlySamplesWithContact) {
  // spin-only on the step schedule loses the cube ~50 ms after the θ step at 3 s.
  const std::vector<std::string> o = {"contact.torsion={plugin: spin-only}", "t_end=3.3"};
  for (const char* name : {"dopri5", "rodas", "radau5"}) {
    const RunResult r = paper_run(o, integrator(name, ""));
    ASSERT_EQ(r.status, RunStatus::ContactLost) << name << ": " << r.status_message;
    EXPECT_GT(r.status_time, 3.0) << name;
    EXPECT_LT(r.status_time, 3.1) << name;
    EXPECT_LE(r.time.back(), r.status_time) << name;
    EXPECT_GT(r.time.back(), r.status_time - 0.01) << name;  // samples up to the last good step
    for (const Sample& s : r.samples)
      EXPECT_GT(std::min(s.penetration[0], s.penetration[1]), 0) << name;
  }
}

TEST(StiffIntegrator, Radau5KeepsItsJacobianOverManyStepsAndReachesTheReference) {
  const RunResult ref = paper_run({"t_end=2"}, integrator("dopri5", "rtol: 1e-11, atol: 1e-13"));
  const RunResult r = paper_run({"t_end=2"}, integrator("radau5", "rtol: 1e-4, atol: 1e-7"));
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  EXPECT_LT(final_distance(r, ref), 1e-6);
  EXPECT_LT(r.stats.jacobians * 5, r.stats.steps) << r.stats.jacobians << " Jacobians";
  EXPECT_LT(r.stats.factorizations * 2, r.stats.steps) << r.stats.factorizations;
}

TEST(StiffIntegrator, AtLargeKOmegaTheImplicitMethodsNeedFarFewerEvaluationsThanDopri5) {
  // k_ω = 1e4 (area-scaled): the spin mode stiffens a hundredfold.
  const std::vector<std::string> base = {"contact.torsion.params.k_omega=1e4", "t_end=2",
                                         "task.schedule=[]"};
  auto run = [&](const std::string& integ) {
    auto o = base;
    o.push_back(integ);
    Simulation sim = test::simulation("configs/paper-reference.yaml", o);
    sim.y0 = consistent_moving_state(sim, 3);
    return run_simulation(sim);
  };
  const RunResult ref = run(integrator("dopri5", "rtol: 1e-12, atol: 1e-14"));
  const RunResult explicit_ = run(integrator("dopri5", "rtol: 1e-6, atol: 1e-9"));
  for (const char* name : {"radau5", "rodas"}) {
    const RunResult r = run(integrator(name, "rtol: 1e-6, atol: 1e-9"));
    ASSERT_EQ(r.status, RunStatus::Ok) << name << ": " << r.status_message;
    EXPECT_LT(final_distance(r, ref), 1e-6) << name;
    if (std::string(name) == "radau5") {
      EXPECT_LT(r.stats.evaluations * 3, explicit_.stats.evaluations)
          << r.stats.evaluations << " vs " << explicit_.stats.evaluations;
    }
  }
}

}  // namespace
}  // namespace torsim
