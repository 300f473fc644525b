// A test kit for integrator authors (GoogleTest): one call runs an
// integrator, configured as you would use it, through reference problems with
// known solutions.
//
//   #include <torsim/testing/integrator_checks.hpp>
//   TEST(MyIntegrator, PassesTheTorsimChecks) {
//     MyIntegrator m(torsim::default_params(MyIntegrator::params()));
//     EXPECT_TRUE(torsim::testing::check_integrator(m, {.accuracy = 1e-5}));
//   }
//
// What is checked (the integrator is restart()ed between problems):
//   - harmonic oscillator y'' = −y, y(0) = 1, over one period 2π: the final
//     state and the state reported at every time of a 1 ms output grid are
//     within `accuracy` of cos t; every grid time is reported once, in order,
//     and advance() ends exactly at t_end;
//   - stiff and time-dependent: y' = −50 (y − sin t) + cos t, y(0) = 1, over
//     10 s (solution sin t + e^(−50 t)): the final state within `accuracy`
//     (an implicit method that mistreats ∂f/∂t fails here);
//   - after_step(): an integrator must call it after every accepted step and
//     stop when it says Stop (Outcome::Stopped, no further step);
//   - (adaptive methods) a right-hand side that turns NaN past y = 0.5 of
//     y' = 1: no step reaching into it is accepted (after_step() never sees a
//     non-finite state) and the advance fails instead of going on.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "torsim/integrator.hpp"

namespace torsim::testing {

struct IntegratorCheckOptions {
  double accuracy = 1e-5;  ///< error allowed on the reference problems, as configured
  bool adaptive = true;    ///< has error control (then must reject non-finite trial steps)
};

namespace detail {

class Oscillator final : public OdeProblem {
 public:
  void derivative(double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    dy(0) = y(1);
    dy(1) = -y(0);
  }
  Verdict after_step(double, Eigen::VectorXd&) override { return Verdict::Continue; }
  bool time_dependent() const override { return false; }
};

class Forced final : public OdeProblem {
 public:
  void derivative(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    dy(0) = -50 * (y(0) - std::sin(t)) + std::cos(t);
  }
  Verdict after_step(double, Eigen::VectorXd&) override { return Verdict::Continue; }
};

/// y' = 1 whose after_step() says Stop once t ≥ 1, and counts its calls.
class Stopper final : public OdeProblem {
 public:
  void derivative(double, const Eigen::VectorXd&, Eigen::VectorXd& dy) override { dy(0) = 1; }
  Verdict after_step(double t, Eigen::VectorXd&) override {
    ++calls;
    if (t >= 1) {
      stopped_at = t;
      return Verdict::Stop;
    }
    return Verdict::Continue;
  }
  int calls = 0;
  double stopped_at = -1;
};

/// y' = 1, but NaN once y > 0.5; records whether after_step() saw a non-finite y.
class NanBeyondHalf final : public OdeProblem {
 public:
  void derivative(double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    dy(0) = y(0) > 0.5 ? std::numeric_limits<double>::quiet_NaN() : 1.0;
  }
  Verdict after_step(double, Eigen::VectorXd& y) override {
    if (!y.allFinite()) saw_nan = true;
    return Verdict::Continue;
  }
  bool saw_nan = false;
};

/// The 1 ms grid up to t_end, comparing each reported state with cos t.
class CosineGrid final : public OutputGrid {
 public:
  explicit CosineGrid(double t_end) : n_(static_cast<long>(std::floor(t_end / 1e-3))) {}
  double next() const override {
    return k_ <= n_ ? static_cast<double>(k_) * 1e-3 : std::numeric_limits<double>::infinity();
  }
  void report(const Eigen::VectorXd& y) override {
    max_error = std::max(max_error, std::abs(y(0) - std::cos(next())));
    ++k_;
  }
  long reported() const { return k_ - 1; }
  long expected() const { return n_; }
  double max_error = 0;

 private:
  long n_, k_ = 1;
};

/// Restarts `integ` and advances the scalar problem p from y(0) = y0 to t_end.
inline Integrator::Outcome advance_scalar(Integrator& integ, OdeProblem& p, double y0, double t_end,
                                          double& t, Eigen::VectorXd& y) {
  integ.restart();
  y.resize(1);
  y(0) = y0;
  t = 0;
  return integ.advance(p, t, y, t_end);
}

}  // namespace detail

/// Runs the reference problems through `integ` (see the file comment).
inline ::testing::AssertionResult check_integrator(Integrator& integ,
                                                   const IntegratorCheckOptions& o = {}) {
  const double two_pi = 2 * 3.14159265358979323846;
  {
    integ.restart();
    detail::Oscillator p;
    detail::CosineGrid grid(two_pi);
    Eigen::VectorXd y(2);
    y << 1, 0;
    double t = 0;
    if (integ.advance(p, t, y, two_pi, grid) != Integrator::Outcome::Reached)
      return ::testing::AssertionFailure()
             << "oscillator: did not reach t_end: " << integ.failure();
    if (t != two_pi)
      return ::testing::AssertionFailure() << "oscillator: ended at t = " << t << ", not 2π";
    if (grid.reported() != grid.expected())
      return ::testing::AssertionFailure() << "oscillator: reported " << grid.reported() << " of "
                                           << grid.expected() << " output times";
    const double e = std::max(std::abs(y(0) - 1), std::abs(y(1)));
    if (!(e <= o.accuracy)) return ::testing::AssertionFailure() << "oscillator: final error " << e;
    if (!(grid.max_error <= o.accuracy))
      return ::testing::AssertionFailure()
             << "oscillator: error " << grid.max_error << " at the output times";
  }
  Eigen::VectorXd y;
  double t = 0;
  {
    detail::Forced p;
    if (detail::advance_scalar(integ, p, 1, 10.0, t, y) != Integrator::Outcome::Reached)
      return ::testing::AssertionFailure() << "forced: did not reach t_end: " << integ.failure();
    const double e = std::abs(y(0) - std::sin(10.0) - std::exp(-500.0));
    if (!(e <= o.accuracy))
      return ::testing::AssertionFailure() << "forced (stiff, time-dependent): final error " << e;
  }
  {
    detail::Stopper p;
    if (detail::advance_scalar(integ, p, 0, 2.0, t, y) != Integrator::Outcome::Stopped)
      return ::testing::AssertionFailure() << "after_step() said Stop, the integrator went on";
    if (p.calls == 0 || t != p.stopped_at)
      return ::testing::AssertionFailure()
             << "stopped at t = " << t << ", after_step() said Stop at " << p.stopped_at;
  }
  if (o.adaptive) {
    detail::NanBeyondHalf p;
    const Integrator::Outcome out = detail::advance_scalar(integ, p, 0, 1.0, t, y);
    if (p.saw_nan || !y.allFinite())
      return ::testing::AssertionFailure() << "accepted a step with a non-finite state";
    if (out == Integrator::Outcome::Reached)
      return ::testing::AssertionFailure() << "reached t_end through a NaN right-hand side";
  }
  return ::testing::AssertionSuccess();
}

}  // namespace torsim::testing
