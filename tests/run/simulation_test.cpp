// run_simulation's output grid (core/run/simulation.cpp): t_k = min(k dt,
// t_end) after the initial sample, and a run of zero length.
#include <gtest/gtest.h>

#include <cstring>

#include "support/support.hpp"

namespace torsim {
namespace {

TEST(OutputGrid, AZeroLengthRunRecordsTheInitialStateOnlyAndEndsOk) {
  Simulation sim = test::simulation("configs/paper.yaml", {"t_end=0"});
  const RunResult r = run_simulation(sim);
  EXPECT_EQ(r.status, RunStatus::Ok) << r.status_message;
  EXPECT_EQ(r.status_time, 0.0);
  ASSERT_EQ(r.time, std::vector<double>{0.0});
  EXPECT_EQ(output_times(sim.config), r.time);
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
  Simulation sim = test::simulation("configs/paper.yaml", {"t_end=0.05", "output.dt=0.02"});
  const RunResult r = run_simulation(sim);
  EXPECT_EQ(r.status, RunStatus::Ok) << r.status_message;
  EXPECT_EQ(r.time, (std::vector<double>{0.0, 0.02, 0.04, 0.05}));
  EXPECT_EQ(output_times(sim.config), r.time);
  EXPECT_EQ(r.status_time, 0.05);
}

TEST(OutputGrid, ARunShorterThanOneIntervalEndsWithItsSampleAtTEnd) {
  Simulation sim = test::simulation("configs/paper.yaml", {"t_end=0.01", "output.dt=1"});
  const RunResult r = run_simulation(sim);
  EXPECT_EQ(r.status, RunStatus::Ok) << r.status_message;
  EXPECT_EQ(r.time, (std::vector<double>{0.0, 0.01}));
}

}  // namespace
}  // namespace torsim
