// The convergence record (ConvergenceTracker, core/run/simulation.cpp):
// settling times against a first-order decay whose answer is known, the
// energy's decrease where the controller's stability argument promises it
// (paper-consistent) and not where the printed law breaks it (paper), and the
// energy's rate against the finite difference of the energy.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "support/support.hpp"

namespace torsim {
namespace {

/// A sample with the position error e along x, every other error zero.
Sample sample_with(double e, double x_d, double energy) {
  Sample s;
  s.setpoint.position = Vec3(x_d, 0, 0);
  s.virtual_position = Vec3(x_d + e, 0, 0);
  s.q = {Vec3::Zero(), Vec3::Zero()};
  s.energy = energy;
  return s;
}

TEST(Convergence, SettlingTimeOfAFirstOrderDecayIsTauLnE0OverTol) {
  // e(t) = e0 exp(-(t - 1)/tau) after x_d steps at t = 1; it leaves the band
  // there and re-enters at tau ln(e0/tol): the record's settling time is the
  // first sample inside, within one sample of it.
  RunConfig::Convergence tol;
  tol.position = 1e-4;
  const double e0 = 5e-3, tau = 0.3, dt = 1e-3;
  ConvergenceTracker tr(tol);
  for (int k = 0; k <= 4000; ++k) {
    const double t = k * dt;
    const bool after = t >= 1 - 1e-12;
    tr.add(t, sample_with(after ? e0 * std::exp(-(t - 1) / tau) : 0, after ? 0.01 : 0, 1.0));
  }
  const ConvergenceRecord r = tr.finish();
  const double expect = tau * std::log(e0 / tol.position);  // 1.1736 s
  EXPECT_TRUE(r.converged[0]);
  EXPECT_GE(r.settling_time[0], expect - 1e-12);
  EXPECT_LE(r.settling_time[0], expect + dt);
  EXPECT_TRUE(r.converged[1] && r.converged[2] && r.converged[3]);
  EXPECT_EQ(r.settling_time[1], 0.0);  // never left its band
  EXPECT_TRUE(r.energy_decreasing);
}

TEST(Convergence, ARampIsMeasuredFromItsEndAndAnErrorLeftOutsideIsNotConverged) {
  RunConfig::Convergence tol;
  tol.position = 1e-3;
  ConvergenceTracker tr(tol);
  // x_d ramps over [1, 2]; the error is 2e-3 until t = 2.5, then 0
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * 1e-3;
    const double xd = t < 1 ? 0 : t < 2 ? 0.01 * (t - 1) : 0.01;
    tr.add(t, sample_with(t >= 1 && t < 2.5 ? 2e-3 : 0, xd, 1.0));
  }
  const ConvergenceRecord r = tr.finish();
  EXPECT_TRUE(r.converged[0]);
  EXPECT_NEAR(r.settling_time[0], 0.5, 1.5e-3);  // from the ramp's end at 2 s
  ConvergenceTracker out(tol);
  for (int k = 0; k <= 100; ++k) out.add(k * 0.01, sample_with(k > 50 ? 5e-3 : 0, 0, 1.0));
  const ConvergenceRecord o = out.finish();
  EXPECT_FALSE(o.converged[0]);
  EXPECT_TRUE(std::isnan(o.settling_time[0]));
  EXPECT_EQ(o.final_error[0], 5e-3);
}

TEST(Convergence, AnEnergyRiseCountsOnlyWhileTheSetpointsHold) {
  RunConfig::Convergence tol;
  ConvergenceTracker step(tol), rise(tol);
  for (int k = 0; k <= 10; ++k) {
    // a rise at the step (k = 5: the setpoint moves) is the step's work, not a failure
    step.add(k, sample_with(0, k >= 5 ? 0.01 : 0, k >= 5 ? 2.0 - 0.01 * k : 1.0 - 0.01 * k));
    rise.add(k, sample_with(0, 0, k == 7 ? 1.5 : 1.0 - 0.01 * k));
  }
  EXPECT_TRUE(step.finish().energy_decreasing);
  const ConvergenceRecord r = rise.finish();
  EXPECT_FALSE(r.energy_decreasing);
  EXPECT_NEAR(r.energy_increase_max, 1.5 - 0.94, 1e-12);
}

TEST(Convergence, ThePaperConsistentLawsEnergyDecreasesBetweenSetpointChangesThePrintedOneDoesNot) {
  // dE/dt = -D while the setpoints hold, for an energy-consistent hand: the
  // controller's stability argument. The law as printed (paper) adds energy.
  Simulation sim = test::simulation("configs/paper-consistent.yaml");
  const RunResult r = run_simulation(sim);
  ASSERT_EQ(r.status, RunStatus::Ok);
  EXPECT_TRUE(r.convergence.energy_decreasing);
  EXPECT_LE(r.convergence.energy_increase_max, 1e-12 * r.initial_energy);
  Simulation printed = test::simulation("configs/paper.yaml");
  const RunResult p = run_simulation(printed);
  EXPECT_FALSE(p.convergence.energy_decreasing);
  EXPECT_GT(p.convergence.energy_increase_max, 1e-8 * p.initial_energy);
  // the energy's rate (dW/dt - D) against the central difference of E, away
  // from the position step (where E jumps, and the 10 ms after it where the
  // transient's third derivative dominates), at two grids: second order
  // (the error falls 4x as dt halves; measured 1.50e-7, 3.75e-8, 9.38e-9 W
  // at 2e-4, 1e-4, 5e-5 s)
  auto fd_error = [](const std::string& dt) {
    Simulation s = test::simulation("configs/paper-consistent.yaml", {"t_end=1.5", "output.dt=" + dt});
    const RunResult q = run_simulation(s);
    double worst = 0, scale = 0;
    for (std::size_t k = 1; k + 1 < q.samples.size(); ++k) {
      const bool near_step = q.time[k] > 1.0 - 3e-4 && q.time[k] < 1.01;
      scale = std::max(scale, std::abs(q.samples[k].energy_rate));
      if (near_step) continue;
      const double fd =
          (q.samples[k + 1].energy - q.samples[k - 1].energy) / (q.time[k + 1] - q.time[k - 1]);
      worst = std::max(worst, std::abs(fd - q.samples[k].energy_rate));
    }
    return std::array<double, 2>{worst, scale};
  };
  const auto [e2, scale] = fd_error("2.0e-4");
  const auto [e1, scale1] = fd_error("1.0e-4");
  EXPECT_GT(scale, 0.01);
  EXPECT_LT(e1, 1e-5 * scale) << "worst " << e1 << " of " << scale;
  EXPECT_NEAR(e2 / e1, 4.0, 0.4) << e2 << " at dt = 2e-4, " << e1 << " at dt = 1e-4";
  // and the paper run's settling after its steps (the record, with the defaults)
  EXPECT_TRUE(p.convergence.converged[0]);
  EXPECT_GT(p.convergence.settling_time[0], 1.0);  // x~ after the 1 s step: slow in y
}

}  // namespace
}  // namespace torsim
