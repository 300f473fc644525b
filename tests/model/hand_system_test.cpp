// The equations of motion as physics: energy balance, constraint
// stabilization, and no allocation in the right-hand side.
#include "torsim/hand_system.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <thread>
#include <tuple>

#include "support/support.hpp"
#include "torsim/run_file.hpp"
#include "torsim/run_writer.hpp"

// Counts heap allocations made by this thread while g_counting is set: by
// replacing malloc, or, under AddressSanitizer (which owns malloc), through
// its allocation hook.
namespace {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
}  // namespace
#if defined(__SANITIZE_ADDRESS__)  // g++
#define TORSIM_TEST_ASAN 1
#elif defined(__has_feature)  // clang
#if __has_feature(address_sanitizer)
#define TORSIM_TEST_ASAN 1
#endif
#endif
#if defined(TORSIM_TEST_ASAN)
// The runtime calls these weak hooks on every allocation and free.
extern "C" void __sanitizer_malloc_hook(const volatile void*, std::size_t) {
  if (g_counting) ++g_allocations;
}
extern "C" void __sanitizer_free_hook(const volatile void*) {}
#else
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* malloc(std::size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(n);
}
#endif

namespace torsim {
namespace {

/// A moving state that satisfies the rolling constraints (A v = 0).
Eigen::VectorXd consistent_moving_state(const Simulation& sim, unsigned seed, double scale) {
  Eigen::VectorXd y = test::moving_state(sim, seed);
  y.segment<12>(StateLayout::v) *= scale;
  Eigen::Matrix<double, 4, 12> A;
  Eigen::Vector4d b;
  sim.hand->constraints(y, A, b);
  const Eigen::Matrix<double, 12, 12> P =
      Eigen::Matrix<double, 12, 12>::Identity() - A.transpose() * (A * A.transpose()).inverse() * A;
  y.segment<12>(StateLayout::v) = P * y.segment<12>(StateLayout::v);
  y(sim.hand->layout().dissipated) = 0;
  return y;
}

RunResult run_from(Simulation& sim, const Eigen::VectorXd& y0) {
  sim.y0 = y0;
  return run_simulation(sim);
}

const std::vector<std::string> kPassive = {"task.schedule=[]", "t_end=1.0",
                                           "integrator.params.rtol=1e-11",
                                           "integrator.params.atol=1e-13", "output.dt=0.01"};

TEST(EnergyAudit, ConsistentTorsionClosesTheBalanceUnderPassiveControl) {
  // Constant setpoints: the controller is a potential plus damping, so
  // E(t) + dissipated(t) = E(0) exactly for the energy-consistent model.
  auto o = kPassive;
  o.push_back("contact.torsion.plugin=paper-consistent");
  Simulation sim = test::simulation("configs/paper-reference.yaml", o);
  const RunResult r = run_from(sim, consistent_moving_state(sim, 3, 0.2));
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  // The run must actually exchange and dissipate energy for the check to mean anything.
  EXPECT_GT(r.samples.back().dissipated, 1e-6 * r.initial_energy);
  EXPECT_LT(r.max_audit_residual, 1e-6 * r.initial_energy)
      << "E0 = " << r.initial_energy << " J, dissipated " << r.samples.back().dissipated << " J";
}

TEST(EnergyAudit, ConsistentTorsionWithAreaFollowingStiffnessClosesTheBalance) {
  auto o = kPassive;
  o.push_back("contact.torsion.plugin=paper-consistent");
  o.push_back("contact.torsion.params.area=follow");
  Simulation sim = test::simulation("configs/paper-reference.yaml", o);
  const RunResult r = run_from(sim, consistent_moving_state(sim, 4, 0.2));
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  EXPECT_LT(r.max_audit_residual, 1e-6 * r.initial_energy);
}

TEST(EnergyAudit, DetectsTheWorkOfThePapersNonGradientTorsionTerm) {
  // The paper's ΔJ_ω finger term is not the gradient of K_ω: on the same
  // motion the audit must show a residual far above the consistent model's.
  double residual[2];
  int k = 0;
  for (const char* model : {"paper-consistent", "paper"}) {
    Simulation sim = test::simulation(
        "configs/paper-reference.yaml", {std::string("contact.torsion.plugin=") + model, "t_end=6.0",
                               "integrator.params.rtol=1e-10", "integrator.params.atol=1e-12"});
    const RunResult r = run_simulation(sim);
    ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
    residual[k++] = r.max_audit_residual / r.initial_energy;
  }
  EXPECT_LT(residual[0], 1e-6);
  EXPECT_GT(residual[1], 1e-3) << "paper model residual (relative) " << residual[1];
}

TEST(Constraints, StabilizationDrivesAViolationToZeroAtRateGamma) {
  // d/dt(A v) = −γ A v: a velocity error decays as exp(−γ t).
  Simulation sim = test::simulation("configs/paper-reference.yaml", {"task.schedule=[]"});
  Eigen::VectorXd y = consistent_moving_state(sim, 5, 0.1);
  Eigen::Matrix<double, 4, 12> A;
  Eigen::Vector4d b;
  sim.hand->constraints(y, A, b);
  y.segment<12>(StateLayout::v) += 1e-3 * A.row(0).transpose().normalized();
  sim.hand->constraints(y, A, b);
  const Eigen::Vector4d Av = A * y.segment<12>(StateLayout::v);
  Eigen::VectorXd dy(sim.hand->size());
  sim.hand->derivative(sim.initial_setpoint, y, dy);
  // d/dt (A v) = Ȧv + A v̇ must equal −γ A v.
  const Eigen::Vector4d rate = b + A * dy.segment<12>(StateLayout::v);
  EXPECT_LT((rate + sim.hand->params().gamma * Av).norm(),
            1e-9 * Av.norm() * sim.hand->params().gamma);
}

TEST(RightHandSide, TheDeclaredKinematicPairsAreExactIdentitiesOfTheDerivative) {
  // What radau5 and rodas eliminate from their Newton systems must hold bit
  // for bit: y'_p = y_v at any state, rolling or slipping; and nothing else
  // is declared (no velocity paired twice, none a quadrature).
  for (const char* config : {"configs/paper-reference.yaml", "configs/paper-slip.yaml"}) {
    Simulation sim = test::simulation(config);
    for (unsigned seed : {1u, 2u, 3u}) {
      const Eigen::VectorXd y = test::moving_state(sim, seed);
      Eigen::VectorXd dy(sim.hand->size());
      sim.hand->derivative(sim.initial_setpoint, y, dy);
      const auto pairs = HandSystem::kinematic_pairs();
      ASSERT_EQ(pairs.size(), 9u);
      for (const KinematicPair& k : pairs) {
        EXPECT_EQ(dy(k.position), y(k.velocity))
            << config << " seed " << seed << ": (" << k.position << ", " << k.velocity << ")";
        EXPECT_LT(k.velocity, sim.hand->layout().dissipated);
      }
    }
  }
}

TEST(RightHandSide, DoesNotAllocate) {
  // The rolling constraint and the slipping patch; the derivative and a sample.
  for (const char* config : {"configs/paper-reference.yaml", "configs/paper-slip.yaml"}) {
    Simulation sim = test::simulation(config);
    const Eigen::VectorXd y = test::moving_state(sim, 2);
    Eigen::VectorXd dy(sim.hand->size());
    Sample s;
    sim.hand->derivative(sim.initial_setpoint, y, dy);  // warm-up
    sim.hand->sample(sim.initial_setpoint, y, s);
    g_allocations = 0;
    g_counting = true;
    for (int i = 0; i < 100; ++i) {
      sim.hand->derivative(sim.initial_setpoint, y, dy);
      sim.hand->sample(sim.initial_setpoint, y, s);
    }
    g_counting = false;
    EXPECT_EQ(g_allocations, 0) << config;
  }
  // The counter itself works: a VectorXd allocates.
  g_counting = true;
  Eigen::VectorXd probe(1000);
  g_counting = false;
  EXPECT_GT(g_allocations, 0);
  EXPECT_EQ(probe.size(), 1000);
}

}  // namespace
}  // namespace torsim

namespace torsim {
namespace {

TEST(EnergyAudit, RampedSetpointsBookTheirWorkAndTheBalanceCloses) {
  Simulation sim = test::simulation(
      "configs/paper-ramps.yaml", {"contact.torsion.plugin=paper-consistent", "t_end=6.0",
                                   "integrator.params.rtol=1e-10", "integrator.params.atol=1e-12"});
  const RunResult r = run_simulation(sim);
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  EXPECT_GT(std::abs(r.samples.back().setpoint_work), 1e-3 * r.initial_energy);
  EXPECT_LT(r.max_audit_residual, 1e-6 * r.initial_energy);
}

TEST(Schedule, RampRatesAreTheTimeDerivativeOfTheSetpoints) {
  const Simulation sim = test::simulation("configs/paper-ramps.yaml");
  for (double t : {1.02, 1.05, 3.07, 5.01, 7.09}) {
    const Setpoint s = setpoint_at(sim, t);
    const double h = 1e-7;
    const Setpoint a = setpoint_at(sim, t + h), b = setpoint_at(sim, t - h);
    EXPECT_LT((s.position_rate - (a.position - b.position) / (2 * h)).norm(), 1e-6) << t;
    EXPECT_NEAR(s.attitude_rate, (a.attitude - b.attitude) / (2 * h), 1e-6) << t;
    EXPECT_NEAR(s.torsion_rate[0], (a.torsion[0] - b.torsion[0]) / (2 * h), 1e-6) << t;
  }
  // After the ramp the new values hold; before it, the old ones.
  EXPECT_NEAR(setpoint_at(sim, 3.1).attitude, 0.1, 1e-15);
  EXPECT_NEAR(setpoint_at(sim, 2.99).attitude, 0.0, 1e-15);
  EXPECT_EQ(setpoint_at(sim, 3.2).attitude_rate, 0.0);
}

/// Takes the samples and keeps nothing.
struct NullSink final : SampleSink {
  long taken = 0;
  void add(double, const Sample&) override { ++taken; }
};

/// Heap allocations of a whole run of `config` at output grid `dt`, samples to a NullSink.
long run_allocations(const char* config, const char* dt, long& samples) {
  Simulation sim = test::simulation(
      config, {"t_end=0.3", std::string("output.dt=") + dt,
               "integrator={plugin: radau5, params: {rtol: 1.0e-4}}"});
  NullSink sink;
  RunOptions o;
  o.sink = &sink;
  g_allocations = 0;
  g_counting = true;
  const RunResult r = run_simulation(sim, o);
  g_counting = false;
  samples = sink.taken;
  EXPECT_EQ(r.status, RunStatus::Ok) << config;
  return g_allocations;
}

TEST(OutputSampling, DoesNotAllocatePerSample) {
  // radau5 reports the grid from its interpolant, so its steps do not depend
  // on the grid: ten times the samples, the same allocations (the output
  // times are reserved once). Rolling, and the slipping patch.
  for (const char* config : {"configs/paper-reference.yaml", "configs/paper-slip.yaml"}) {
    long coarse = 0, fine = 0;
    const long a = run_allocations(config, "1e-3", coarse);
    const long b = run_allocations(config, "1e-4", fine);
    ASSERT_EQ(coarse, 301) << config;
    ASSERT_EQ(fine, 3001) << config;
    EXPECT_EQ(b, a) << config << ": " << b - a << " more allocations for " << fine - coarse
                    << " more samples";
  }
}

/// A sample of the paper scenario in motion, for the sinks' allocation tests.
Sample moving_sample(const Simulation& sim) {
  Sample s;
  sim.hand->sample(sim.initial_setpoint, test::moving_state(sim, 3), s);
  return s;
}

std::string temp_file(const std::string& stem) {
  return ::testing::TempDir() + "/" + stem + "_" + std::to_string(getpid()) + ".h5";
}

TEST(OutputSampling, TheFileStreamAllocatesOnlyPerBlock) {
  // RunFileStream::add fills its block, sized once; only writing a full
  // block to the file (every kBlock samples) calls into HDF5.
  Simulation sim = test::simulation("configs/paper-reference.yaml");
  const Sample s = moving_sample(sim);
  const std::string path = temp_file("torsim_alloc");
  RunFileStream stream(path, sim.config.output, sim.hand->params(), 3 * RunFileStream::kBlock);
  g_allocations = 0;
  g_counting = true;
  for (std::size_t i = 0; i + 1 < RunFileStream::kBlock; ++i) stream.add(1e-3 * i, s);
  g_counting = false;
  EXPECT_EQ(g_allocations, 0) << "in " << RunFileStream::kBlock - 1 << " samples";
}

TEST(OutputSampling, ADeferredFileHoldsItsSamplesWithoutAllocating) {
  // torsim run's file while its module loads: the samples are held in memory
  // reserved once (DeferredRunFile's hold), so holding allocates nothing.
  Simulation sim = test::simulation("configs/paper-reference.yaml");
  const Sample s = moving_sample(sim);
  const std::string path = temp_file("torsim_alloc_deferred");
  std::atomic<bool> released{false};
  DeferredRunFile file(path + ".tmp", 3000, [&] {
    while (!released.load()) std::this_thread::sleep_for(std::chrono::microseconds(100));
    return DeferredRunFile::Opener([&] {
      return std::make_unique<RunFileStream>(path, sim.config.output, sim.hand->params(), 3000);
    });
  });
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 3000; ++i) file.add(1e-3 * i, s);
  g_counting = false;
  released = true;
  EXPECT_EQ(g_allocations, 0) << "in 3000 held samples";
  file.file();
  EXPECT_EQ(file.held(), 3000u);
}

}  // namespace
}  // namespace torsim
