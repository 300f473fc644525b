// torsim::Stepper (core/run/stepper.cpp): stepping along the output grid is
// run_simulation bit for bit; a setpoint set between steps is the whole run
// with that schedule step; a Stepper destroyed or changed while its run
// thread waits stops it cleanly (the ThreadSanitizer stage runs these).
#include "torsim/stepper.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "support/support.hpp"

namespace torsim {
namespace {

std::shared_ptr<const Registry> registry() {
  return {&test::registry(), [](const Registry*) {}};  // the tests' registry lives on
}

bool same(const Sample& a, const Sample& b) {
  return a.q == b.q && a.qd == b.qd && a.u == b.u && a.x == b.x && a.xd == b.xd && a.w == b.w &&
         a.quat == b.quat && a.energy == b.energy && a.dissipated == b.dissipated &&
         a.normal_force == b.normal_force && a.strain_energy == b.strain_energy && a.lambda == b.lambda &&
         a.setpoint_work == b.setpoint_work;
}

TEST(Stepper, SteppingAlongTheOutputGridIsTheWholeRunBitForBit) {
  const RunConfig c = test::load("configs/paper.yaml", {"t_end=3"});
  Simulation sim = build_simulation(c, test::registry());
  const RunResult whole = run_simulation(sim);
  Stepper st(c, registry());
  EXPECT_EQ(st.time(), 0.0);
  for (std::size_t k = 1; k < whole.time.size(); k += 7) st.advance_to(whole.time[k]);
  st.advance_to(c.t_end);
  ASSERT_TRUE(st.finished());
  EXPECT_EQ(st.status(), RunStatus::Ok);
  ASSERT_EQ(st.times(), whole.time);
  for (std::size_t k = 0; k < whole.time.size(); ++k)
    ASSERT_TRUE(same(st.samples()[k], whole.samples[k])) << "sample " << k << " t " << whole.time[k];
  EXPECT_EQ(std::memcmp(st.state().data(), whole.final_state.data(),
                        sizeof(double) * static_cast<std::size_t>(whole.final_state.size())),
            0);
}

TEST(Stepper, ASetpointSetBetweenStepsIsTheWholeRunWithThatScheduleStep) {
  // rk4 at a step dividing the output grid: the state at an output time is a
  // step's end, as at a breakpoint of the schedule
  const std::string rk4 = "integrator={plugin: rk4, params: {dt: 1.0e-4}}";
  const RunConfig c = test::load("configs/paper.yaml",
                                 {"t_end=2", rk4, "task.schedule=[{t: 0.5, attitude: 0.05}]"});
  const RunConfig with = test::load(
      "configs/paper.yaml",
      {"t_end=2", rk4, "task.schedule=[{t: 0.5, attitude: 0.05}, {t: 1.2, torsion: [0.2, -0.2]}]"});
  Simulation sim = build_simulation(with, test::registry());
  const RunResult whole = run_simulation(sim);
  Stepper st(c, registry());
  st.advance_to(1.2);
  ASSERT_NEAR(st.time(), 1.2, 1e-12);
  ScheduleEntry e;
  e.torsion = std::array<double, 2>{0.2, -0.2};
  st.set_setpoint(e);
  EXPECT_EQ(st.setpoint().torsion[0], 0.2);
  st.advance_to(2);
  ASSERT_EQ(st.times(), whole.time);
  for (std::size_t k = 0; k < whole.time.size(); ++k)
    ASSERT_TRUE(same(st.samples()[k], whole.samples[k])) << "sample " << k << " t " << whole.time[k];
}

TEST(Stepper, DestroyedOrResetWhileItsRunThreadWaitsItStopsCleanly) {
  const RunConfig c = test::load("configs/paper.yaml", {"t_end=1"});
  for (int k = 0; k < 5; ++k) {
    Stepper st(c, registry());
    st.advance_to(0.1 * k);
    if (k % 2) st.reset();
    if (k % 2)
      EXPECT_EQ(st.time(), 0.0);
    else
      EXPECT_NEAR(st.time(), 0.1 * k, 1e-12);
  }
  Stepper st(c, registry());
  st.advance_to(0.3);
  Eigen::VectorXd y = st.state();
  y(StateLayout::qd + 2) += 0.01;
  st.set_state(y);
  EXPECT_EQ(st.state()(StateLayout::qd + 2), y(StateLayout::qd + 2));
  Eigen::VectorXd bad = y;
  bad(StateLayout::quat) = 2;
  EXPECT_THROW(st.set_state(bad), Error);
  EXPECT_THROW(st.set_state(Eigen::VectorXd::Zero(3)), Error);
  st.advance_to(1);
  EXPECT_TRUE(st.finished());
  EXPECT_THROW(st.set_setpoint(ScheduleEntry{}), Error);
}

}  // namespace
}  // namespace torsim
