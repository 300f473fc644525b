// run_simulation's output grid (core/run/simulation.cpp): t_k = min(k dt,
// t_end) after the initial sample, and a run of zero length.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "support/support.hpp"

namespace torsim {
namespace {

TEST(OutputGrid, AZeroLengthRunRecordsTheInitialStateOnlyAndEndsOk) {
  Simulation sim = test::simulation("configs/paper-reference.yaml", {"t_end=0"});
  const RunResult r = run_simulation(sim);
  EXPECT_EQ(r.status, RunStatus::Ok) << r.status_message;
  EXPECT_EQ(r.status_time, 0.0);
  ASSERT_EQ(r.time, std::vector<double>{0.0});
  EXPECT_EQ(output_times(sim.config), r.time);
  EXPECT_EQ(output_sample_count(sim.config), r.time.size());
  ASSERT_EQ(r.samples.size(), 1U);
  EXPECT_EQ(r.stats.steps, 0);
  EXPECT_EQ(r.stats.evaluations, 0);
  // Nothing moved: the final state is the initial one, bit for bit, and the
  // one sample is of that state.
  ASSERT_EQ(r.final_state.size(), sim.y0.size());
  EXPECT_EQ(std::memcmp(r.final_state.data(), sim.y0.data(),
                        sizeof(double) * static_cast<std::size_t>(sim.y0.size())),
            0);
  EXPECT_EQ(r.samples[0].x, Vec3(sim.y0.segment<3>(StateLayout::x)));
  EXPECT_EQ(r.samples[0].quat, Eigen::Vector4d(sim.y0.segment<4>(StateLayout::quat)));
  EXPECT_EQ(r.samples[0].q[0], Vec3(sim.y0.segment<3>(StateLayout::q)));
  EXPECT_EQ(r.samples[0].q[1], Vec3(sim.y0.segment<3>(StateLayout::q + 3)));
}

TEST(OutputGrid, EndsAtTEndWhenTEndIsNotAMultipleOfDt) {
  Simulation sim = test::simulation("configs/paper-reference.yaml", {"t_end=0.05", "output.dt=0.02"});
  const RunResult r = run_simulation(sim);
  EXPECT_EQ(r.status, RunStatus::Ok) << r.status_message;
  EXPECT_EQ(r.time, (std::vector<double>{0.0, 0.02, 0.04, 0.05}));
  EXPECT_EQ(output_times(sim.config), r.time);
  EXPECT_EQ(output_sample_count(sim.config), r.time.size());
  EXPECT_EQ(r.status_time, 0.05);
}

TEST(OutputGrid, ARunShorterThanOneIntervalEndsWithItsSampleAtTEnd) {
  Simulation sim = test::simulation("configs/paper-reference.yaml", {"t_end=0.01", "output.dt=1"});
  const RunResult r = run_simulation(sim);
  EXPECT_EQ(r.status, RunStatus::Ok) << r.status_message;
  EXPECT_EQ(r.time, (std::vector<double>{0.0, 0.01}));
  EXPECT_EQ(output_sample_count(sim.config), 2u);
}

/// The setpoint fields, bit for bit.
bool same_setpoint(const Setpoint& a, const Setpoint& b) {
  const auto bits = [](double x) {
    std::uint64_t u;
    std::memcpy(&u, &x, sizeof u);
    return u;
  };
  bool same = bits(a.attitude) == bits(b.attitude) && bits(a.grasp_force) == bits(b.grasp_force) &&
              bits(a.attitude_rate) == bits(b.attitude_rate) &&
              bits(a.grasp_force_rate) == bits(b.grasp_force_rate);
  for (int k = 0; k < 3; ++k)
    same = same && bits(a.position(k)) == bits(b.position(k)) &&
           bits(a.position_rate(k)) == bits(b.position_rate(k));
  for (int i = 0; i < 2; ++i)
    same = same && bits(a.torsion[i]) == bits(b.torsion[i]) &&
           bits(a.torsion_rate[i]) == bits(b.torsion_rate[i]);
  return same;
}

TEST(OutputGrid, EverySampleRecordsTheScheduleSetpointAtItsTime) {
  // Steps (paper.yaml: a sample at a step's time is taken after it) and
  // ramps (paper-ramps.yaml: the setpoint and its rate follow t), on the
  // grid and across the breakpoints, bit for bit.
  for (const char* config : {"configs/paper-reference.yaml", "configs/paper-ramps.yaml"}) {
    Simulation sim = test::simulation(
        config, {"output.dt=0.01", "integrator={plugin: radau5, params: {rtol: 1.0e-3}}"});
    const RunResult r = run_simulation(sim);
    ASSERT_EQ(r.status, RunStatus::Ok) << config << ": " << r.status_message;
    ASSERT_EQ(r.samples.size(), r.time.size());
    int ramping = 0;
    for (std::size_t k = 0; k < r.time.size(); ++k) {
      const Setpoint want = setpoint_at(sim, r.time[k]);
      ramping += want.attitude_rate != 0 || want.grasp_force_rate != 0 || want.position_rate.norm() > 0;
      ASSERT_TRUE(same_setpoint(r.samples[k].setpoint, want))
          << config << ": the sample at t = " << r.time[k] << " records attitude "
          << r.samples[k].setpoint.attitude << " (rate " << r.samples[k].setpoint.attitude_rate
          << "), the schedule has " << want.attitude << " (rate " << want.attitude_rate << ")";
    }
    if (std::string(config).find("ramps") != std::string::npos) {
      EXPECT_GT(ramping, 10) << "no sample inside a ramp: the case tests nothing";
    }
  }
}

}  // namespace
}  // namespace torsim
