// The test kit's recorded paper trajectory (paper_trajectory_data.inc) is the
// engine's: regenerated here and compared, and each record's ContactMotion
// gives a model what the engine gives it at that state.
#include <gtest/gtest.h>

#include "paper_trajectory_recorder.hpp"
#include "support/support.hpp"
#include "torsim/testing/contact_motion.hpp"

namespace torsim {
namespace {

TEST(PaperTrajectory, TheRecordedTableIsTheCurrentEnginesRun) {
  const std::vector<test::ContactRow> rows = test::record_paper_contacts(20);
  ASSERT_EQ(static_cast<int>(rows.size()), testing::detail::kPaperTrajectoryRows)
      << "regenerate with: cmake --build build --target kit-trajectory";
  // Printed with 9 significant digits; compared at 1e-8 of each column's
  // largest value (a compiler's rounding moves a near-zero entry by more
  // than its own size).
  test::ContactRow scale{};
  for (const test::ContactRow& r : rows)
    for (std::size_t j = 0; j < r.size(); ++j) scale[j] = std::max(scale[j], std::abs(r[j]));
  for (std::size_t k = 0; k < rows.size(); ++k)
    for (std::size_t j = 0; j < rows[k].size(); ++j) {
      const double want = rows[k][j], got = testing::detail::kPaperTrajectory[k][j];
      ASSERT_NEAR(got, want, 1e-8 * scale[j] + 1e-300)
          << "row " << k << ", column " << j
          << ": regenerate with: cmake --build build --target kit-trajectory";
    }
}

TEST(PaperTrajectory, ARecordsMotionIsWhatTheEngineGivesTheModels) {
  // The first record (t = 0) of each finger against the engine's contact states at y0.
  Simulation sim = test::simulation("configs/paper-reference.yaml");
  std::array<ContactState, 2> c;
  sim.hand->contact_states(sim.initial_setpoint, sim.y0, c);
  const auto& recs = testing::paper_trajectory();
  ASSERT_GE(recs.size(), 1000u);
  for (int i = 0; i < 2; ++i) {
    const ContactState m = recs[static_cast<std::size_t>(i)].motion.at(0);
    EXPECT_EQ(m.finger, c[i].finger);
    EXPECT_NEAR(m.radius, c[i].radius, 1e-15);
    EXPECT_NEAR(m.penetration, c[i].penetration, 1e-12);
    EXPECT_NEAR(m.penetration0, c[i].penetration0, 1e-12);
    EXPECT_NEAR(m.normal_force, c[i].normal_force, 1e-8);
    EXPECT_LT((m.normal - c[i].normal).norm(), 1e-8);
    EXPECT_LT((m.tangent_y - c[i].tangent_y).norm(), 1e-8);
    EXPECT_LT((m.J_omega - c[i].J_omega).norm(), 1e-8);
    EXPECT_LT((m.J_omega0 - c[i].J_omega0).norm(), 1e-8);
    EXPECT_LT((m.omega_tip - c[i].omega_tip).norm(), 1e-8);
  }
}

TEST(PaperTrajectory, RecordsAMovingStateAtEveryStep) {
  // The kit's trajectory covers the schedule: the relative spin is not
  // zero after the torsion steps (5 s, 7 s), and both fingers are recorded.
  double max_spin = 0;
  int fingers[2] = {0, 0};
  for (const auto& r : testing::paper_trajectory()) {
    ++fingers[r.motion.finger];
    if (r.t > 5) max_spin = std::max(max_spin, std::abs(r.motion.spin()));
  }
  EXPECT_EQ(fingers[0], fingers[1]);
  EXPECT_GT(max_spin, 0.1);
}

}  // namespace
}  // namespace torsim
