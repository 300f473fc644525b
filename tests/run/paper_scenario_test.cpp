// The paper's outcomes (Sec. IV, Figs. 4-5) on configs/paper.yaml, with the
// tolerances the paper's "small steady errors" allow.
#include <gtest/gtest.h>

#include <cmath>

#include "support/support.hpp"

namespace torsim {
namespace {

struct PaperRun {
  Simulation sim;
  RunResult r;
  std::size_t at(double t) const {
    const auto it = std::lower_bound(r.time.begin(), r.time.end(), t - 1e-12);
    return static_cast<std::size_t>(it - r.time.begin());
  }
};

const PaperRun& paper() {
  static PaperRun p = [] {
    PaperRun run{test::simulation("configs/paper-reference.yaml"), {}};
    run.r = run_simulation(run.sim);
    return run;
  }();
  return p;
}

TEST(PaperScenario, RunsToTheEndWithoutLosingContact) {
  EXPECT_EQ(paper().r.status, RunStatus::Ok) << paper().r.status_message;
  EXPECT_DOUBLE_EQ(paper().r.time.back(), 10.0);
}

TEST(PaperScenario, RollingConstraintHoldsAlongTheRun) {
  EXPECT_LT(paper().r.max_constraint_residual, 1e-9);
}

TEST(PaperScenario, RollingForcesCarryTheWeightBeforeTheSetpointsMove) {
  const PaperRun& p = paper();
  const double half_weight = 0.5 * p.sim.config.hand.object_mass * p.sim.config.hand.gravity;
  for (double t : {0.5, 0.9}) {
    const Sample& s = p.r.samples[p.at(t)];
    EXPECT_NEAR(std::abs(s.lambda(1)), half_weight, 1e-3 * half_weight) << "t = " << t;
    EXPECT_NEAR(std::abs(s.lambda(3)), half_weight, 1e-3 * half_weight) << "t = " << t;
    EXPECT_LT(std::abs(s.lambda(0)), 1e-3 * half_weight);
    EXPECT_LT(std::abs(s.lambda(2)), 1e-3 * half_weight);
  }
}

TEST(PaperScenario, GraspForceConvergesToTheDesiredForce) {
  const Sample& s = paper().r.samples.back();
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(s.normal_force[i], 0.5, 0.05 * 0.5) << "finger " << i + 1;
}

TEST(PaperScenario, VirtualPositionReachesItsSetpoint) {
  const Sample& s = paper().r.samples.back();
  EXPECT_LT((s.virtual_position - s.setpoint.position).norm(), 0.5e-3);
}

TEST(PaperScenario, VirtualAttitudeReachesItsSetpointWithASmallError) {
  const Sample& s = paper().r.samples.back();
  EXPECT_NEAR(s.virtual_attitude, s.setpoint.attitude, 0.05 * std::abs(s.setpoint.attitude));
}

TEST(PaperScenario, TorsionalJointsReachTheirSetpointsWithSmallErrors) {
  const Sample& s = paper().r.samples.back();
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(s.q[i](2), s.setpoint.torsion[i], 0.1 * std::abs(s.setpoint.torsion[i]))
        << "finger " << i + 1;
  }
}

TEST(PaperScenario, StrainPotentialStaysBoundedWhileTheTorsionOscillates) {
  const PaperRun& p = paper();
  const Sample& a = p.r.samples[p.at(8.0)];
  const Sample& b = p.r.samples.back();
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(a.strain_energy[i], 0);
    EXPECT_LT(b.strain_energy[i], 1.05 * a.strain_energy[i]) << "finger " << i + 1;
  }
}

TEST(PaperScenario, LiteralStiffnessRunsAndLocksTheFingertips) {
  // docs/model.md §3: k_ω = 100 N·m/rad taken literally locks the tips to the
  // object; θ̃ barely leaves zero.
  Simulation sim = test::simulation("configs/paper-literal.yaml");
  const RunResult r = run_simulation(sim);
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  const Sample& s = r.samples.back();
  EXPECT_LT(std::abs(s.virtual_attitude), 0.1 * 0.1);
}

TEST(ContactLoss, ReleasingTheGraspLetsTheCubeFallAndIsRecorded) {
  Simulation sim = test::simulation("configs/paper-reference.yaml",
                                    {"task.schedule=[{t: 0.2, grasp_force: 0.0}]", "t_end=3.0"});
  const RunResult r = run_simulation(sim);
  EXPECT_EQ(r.status, RunStatus::ContactLost);
  EXPECT_GT(r.status_time, 0.2);
  EXPECT_LT(r.status_time, 3.0);
  EXPECT_NE(r.status_message.find("lost contact"), std::string::npos) << r.status_message;
  // What was computed before is kept, on the output grid.
  ASSERT_FALSE(r.time.empty());
  EXPECT_LE(r.time.back(), r.status_time);
  EXPECT_GT(r.time.back(), r.status_time - 2 * sim.config.output_dt);
}

TEST(Divergence, AnUnstableStepIsRecordedAsDivergedWithTimeAndReason) {
  // RK4 at dt = 2e-3, ten times its stability limit on this model.
  Simulation sim = test::simulation("configs/paper-reference.yaml",
                                    {"integrator={plugin: rk4, params: {dt: 2e-3}}", "t_end=1.0"});
  const RunResult r = run_simulation(sim);
  EXPECT_EQ(r.status, RunStatus::Diverged) << r.status_message;
  EXPECT_GT(r.status_time, 0);
  EXPECT_LT(r.status_time, 0.1);
  EXPECT_NE(r.status_message.find("blew up"), std::string::npos) << r.status_message;
  EXPECT_LE(r.time.back(), r.status_time);  // the samples up to it are kept
}

TEST(Divergence, AStepSizeBelowDtMinAndTheStepBudgetAreRecordedAsDiverged) {
  Simulation a = test::simulation(
      "configs/paper-reference.yaml",
      {"integrator={plugin: dopri5, params: {dt_initial: 1e-3, dt_min: 1e-3}}", "t_end=1.0"});
  const RunResult ra = run_simulation(a);
  EXPECT_EQ(ra.status, RunStatus::Diverged);
  EXPECT_NE(ra.status_message.find("fell below dt_min"), std::string::npos) << ra.status_message;
  Simulation b = test::simulation("configs/paper-reference.yaml", {"max_steps=100", "t_end=1.0"});
  const RunResult rb = run_simulation(b);
  EXPECT_EQ(rb.status, RunStatus::Diverged);
  EXPECT_NE(rb.status_message.find("max_steps = 100"), std::string::npos) << rb.status_message;
  EXPECT_GT(rb.status_time, 0);
}

}  // namespace
}  // namespace torsim
