// The Radau IIA tableau radau5 builds at start: its order conditions and the
// split of A⁻¹ into one real and one complex eigenvalue; its steps on a
// piecewise-smooth problem end at the switch.
#include "radau5/radau5.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>


namespace torsim::integrators {
namespace {

TEST(RadauTableau, QuadratureIsExactToDegreeFourAndStagesToDegreeTwo) {
  const RadauTableau& t = RadauTableau::get();
  // B(5): Σ_j b_j c_j^(k−1) = 1/k, k = 1..5, with b the last row (stiffly accurate).
  for (int k = 1; k <= 5; ++k) {
    double s = 0;
    for (int j = 0; j < 3; ++j) s += t.A(2, j) * std::pow(t.c(j), k - 1);
    EXPECT_NEAR(s, 1.0 / k, 1e-14) << "B(" << k << ")";
  }
  // C(3): Σ_j a_ij c_j^(k−1) = c_i^k / k, k = 1..3 (collocation).
  for (int i = 0; i < 3; ++i)
    for (int k = 1; k <= 3; ++k) {
      double s = 0;
      for (int j = 0; j < 3; ++j) s += t.A(i, j) * std::pow(t.c(j), k - 1);
      EXPECT_NEAR(s, std::pow(t.c(i), k) / k, 1e-14) << "C(" << k << ") row " << i;
    }
}

TEST(RadauTableau, TransformationBlockDiagonalizesTheInverse) {
  const RadauTableau& t = RadauTableau::get();
  const Eigen::Matrix3d L = t.Tinv * t.A.inverse() * t.T;
  EXPECT_NEAR(L(0, 1), 0, 1e-12);
  EXPECT_NEAR(L(0, 2), 0, 1e-12);
  EXPECT_NEAR(L(1, 0), 0, 1e-12);
  EXPECT_NEAR(L(2, 0), 0, 1e-12);
  EXPECT_NEAR(L(1, 1), L(2, 2), 1e-12);
  EXPECT_NEAR(L(1, 2), -L(2, 1), 1e-12);
  // The eigenvalues of A in closed form (Hairer & Wanner II, §IV.8):
  // 1/γ = (6 + 81^⅓ − 9^⅓)/30 and α̂ ± iβ̂ with α̂ = (12 − 81^⅓ + 9^⅓)/60,
  // β̂ = √3 (81^⅓ + 9^⅓)/60. With T = [real eigenvector, Re v, Im v], W₂ + iW₃
  // carries the eigenvalue 1/(α̂ + iβ̂) of A⁻¹ (negative imaginary part).
  const double c81 = std::cbrt(81.0), c9 = std::cbrt(9.0);
  EXPECT_NEAR(t.gamma, 30 / (6 + c81 - c9), 1e-12);
  const std::complex<double> ev((12 - c81 + c9) / 60, std::sqrt(3.0) * (c81 + c9) / 60);
  const std::complex<double> mu = 1.0 / ev;
  EXPECT_NEAR(t.mu.real(), mu.real(), 1e-12);
  EXPECT_NEAR(t.mu.imag(), mu.imag(), 1e-12);
}

/// y' = 1 below y = 1 and y' = 1 − λ (y − 1) above it: f is continuous with
/// a kink at t = 1, after which y = 1 + (1 − e^(−λ (t − 1)))/λ. One switching
/// function, g = y − 1; `switches` false hides it (the integrator then steps
/// across the kink). The branch held is the one evaluated, beyond g = 0 too.
class Kink final : public OdeProblem {
 public:
  Kink(bool switches, double lambda) : switches_(switches), lambda_(lambda) {}
  static double exact(double t, double lambda) {
    return t <= 1 ? t : 1 + (1 - std::exp(-lambda * (t - 1))) / lambda;
  }
  void derivative(double, const Eigen::VectorXd& y, Eigen::VectorXd& d) override {
    const bool above = held_ != 0 ? held_ > 0 : y(0) > 1;
    d(0) = above ? 1 - lambda_ * (y(0) - 1) : 1.0;
  }
  Verdict after_step(double t, Eigen::VectorXd&) override {
    ends.push_back(t);
    return Verdict::Continue;
  }
  bool time_dependent() const override { return false; }
  int switches() const override { return switches_ ? 1 : 0; }
  void switching(double, const Eigen::VectorXd& y, double* g) override { g[0] = y(0) - 1; }
  void hold(std::span<const signed char> b) override {
    held_ = b.empty() ? 0 : b[0];
    holds.push_back(held_);
  }
  std::vector<double> ends;        ///< the accepted steps' end times
  std::vector<signed char> holds;  ///< the branches held, in turn

 private:
  bool switches_;
  double lambda_;
  signed char held_ = 0;
};

struct KinkRun {
  double error = 0, nearest_end = 0;  ///< |y(2) − exact|, min over the steps' ends of |t − 1|
  Integrator::Stats stats;
  std::vector<signed char> holds;
};
KinkRun run_kink(bool switches, double lambda, double rtol) {
  ParamSet p = default_params(Radau5::params());
  p.set("rtol", rtol);
  p.set("atol", rtol);
  Radau5 integ(p);
  Kink k(switches, lambda);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(1);
  double t = 0;
  EXPECT_EQ(integ.advance(k, t, y, 2.0), Integrator::Outcome::Reached);
  KinkRun r;
  r.error = std::abs(y(0) - Kink::exact(2.0, lambda));
  r.nearest_end = 1;
  for (double e : k.ends) r.nearest_end = std::min(r.nearest_end, std::abs(e - 1));
  r.stats = integ.stats();
  r.holds = k.holds;
  return r;
}

TEST(Radau5Switches, AStepEndsAtTheKinkAndTheSolutionKeepsItsAccuracy) {
  for (double lambda : {1.0, 1e4}) {  // a smooth turn, and a stiff transient after it
    const KinkRun held = run_kink(true, lambda, 1e-8);
    EXPECT_EQ(held.stats.events, 1) << "lambda " << lambda;
    // the root of the dense output's g, which is y's error (y' = 1) off the kink
    EXPECT_LT(held.nearest_end, 1e-8) << "lambda " << lambda;
    // the law held below the kink, then above it
    ASSERT_EQ(held.holds.size(), 2u);
    EXPECT_EQ(held.holds[0], -1);
    EXPECT_EQ(held.holds[1], 1);
    EXPECT_LT(held.error, 1e-8) << "lambda " << lambda;
    // Stepping across the kink instead costs rejected steps.
    const KinkRun across = run_kink(false, lambda, 1e-8);
    EXPECT_EQ(across.stats.events, 0);
    EXPECT_LT(held.stats.rejected, across.stats.rejected) << "lambda " << lambda;
  }
}

/// y' = +1 below y = 1 and −1 above it (a discontinuous f, against the
/// contract: each branch drives the state back across the surface at once).
/// Holding would switch without end; the integrator must let the law follow
/// the state (branch 0) and step on, the state kept at the surface.
class Chatter final : public OdeProblem {
 public:
  void derivative(double, const Eigen::VectorXd& y, Eigen::VectorXd& d) override {
    const bool above = held_ != 0 ? held_ > 0 : y(0) > 1;
    d(0) = above ? -1.0 : 1.0;
  }
  Verdict after_step(double, Eigen::VectorXd&) override { return Verdict::Continue; }
  bool time_dependent() const override { return false; }
  int switches() const override { return 1; }
  void switching(double, const Eigen::VectorXd& y, double* g) override { g[0] = y(0) - 1; }
  void hold(std::span<const signed char> b) override { held_ = b.empty() ? 0 : b[0]; }

 private:
  signed char held_ = 0;
};

TEST(Radau5Switches, ASwitchThatComesBackAtOnceDoesNotStallTheIntegration) {
  ParamSet p = default_params(Radau5::params());
  p.set("rtol", 1e-6);
  p.set("atol", 1e-6);
  p.set("dt_min", 1e-14);
  Radau5 integ(p);
  Chatter c;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(1);
  double t = 0;
  ASSERT_EQ(integ.advance(c, t, y, 3.0), Integrator::Outcome::Reached) << integ.failure();
  EXPECT_NEAR(y(0), 1.0, 1e-4);  // at the surface, where both branches push it
  EXPECT_LT(integ.stats().events, 1000);
  EXPECT_LT(integ.stats().steps + integ.stats().rejected, 100000);
}

}  // namespace
}  // namespace torsim::integrators
