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
//   - the same oscillator as θ' = ω, ω' = −θ with its running integral
//     E' = ω² (E(2π) = π), declaring the pair (θ, ω) and the quadrature E:
//     all three within `accuracy` at 2π (an implicit method that eliminates
//     them from its Newton systems wrongly fails here);
//   - stiff and time-dependent: y' = −50 (y − sin t) + cos t, y(0) = 1, over
//     10 s (solution sin t + e^(−50 t)): the final state within `accuracy`
//     (an implicit method that mistreats ∂f/∂t fails here);
//   - after_step(): an integrator must call it after every accepted step and
//     stop when it says Stop (Outcome::Stopped, no further step);
//   - (adaptive methods) a right-hand side that turns NaN past y = 0.5 of
//     y' = 1: no step reaching into it is accepted (after_step() never sees a
//     non-finite state) and the advance fails instead of going on.
// Each is a named check (the report's names: oscillator_accuracy,
// dense_output, ends_at_t_end, kinematic_pairs, stiff_forced, stop_honoured,
// nan_rejected),
// reported with expected, actual and tolerance (torsim/testing/kit.hpp);
// IntegratorCheckOptions::only runs some alone.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "torsim/integrator.hpp"
#include "torsim/testing/kit.hpp"

namespace torsim::testing {

struct IntegratorCheckOptions {
  double accuracy = 1e-5;  ///< error allowed on the reference problems, as configured
  bool adaptive = true;    ///< has error control (then must reject non-finite trial steps)
  std::vector<std::string> only;  ///< run only these checks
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

/// θ' = ω, ω' = −θ, E' = ω², declaring (θ, ω) a kinematic pair and E a quadrature.
class SecondOrder final : public OdeProblem {
 public:
  void derivative(double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    dy(0) = y(1);
    dy(1) = -y(0);
    dy(2) = y(1) * y(1);
  }
  Verdict after_step(double, Eigen::VectorXd&) override { return Verdict::Continue; }
  bool time_dependent() const override { return false; }
  int quadratures() const override { return 1; }
  std::span<const KinematicPair> kinematic_pairs() const override { return pair_; }

 private:
  KinematicPair pair_[1] = {{0, 1}};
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

/// Runs the reference problems through `integ` (see the file comment), each
/// a named check: oscillator_accuracy, dense_output, ends_at_t_end,
/// kinematic_pairs, stiff_forced, stop_honoured, nan_rejected (adaptive methods).
inline ::testing::AssertionResult check_integrator(Integrator& integ,
                                                   const IntegratorCheckOptions& o = {}) {
  KitOptions ko;
  ko.only = o.only;
  Report rep("integrator", ko);
  const double two_pi = 2 * 3.14159265358979323846;
  const bool acc = rep.wants("oscillator_accuracy"), dense = rep.wants("dense_output"),
             ends = rep.wants("ends_at_t_end");
  if (acc || dense || ends) {
    integ.restart();
    detail::Oscillator p;
    detail::CosineGrid grid(two_pi);
    Eigen::VectorXd y(2);
    y << 1, 0;
    double t = 0;
    const Integrator::Outcome out = integ.advance(p, t, y, two_pi, grid);
    const std::string failure = out == Integrator::Outcome::Reached ? "" : integ.failure();
    auto where = [&] { return "y'' = -y, y(0) = 1 over 2 pi" + (failure.empty() ? "" : ": " + failure); };
    if (ends) {
      rep.holds("ends_at_t_end", "outcome reached", out == Integrator::Outcome::Reached, 1, 0, where);
      rep.near("ends_at_t_end", "t", two_pi, t, 0.0, where);
    }
    if (acc) {
      rep.near("oscillator_accuracy", "y(2 pi)", 1.0, y(0), o.accuracy, where);
      rep.near("oscillator_accuracy", "y'(2 pi)", 0.0, y(1), o.accuracy, where);
    }
    if (dense) {
      rep.near("dense_output", "output times reported", double(grid.expected()),
               double(grid.reported()), 0.0, where);
      rep.at_least("dense_output", "-max |y(t_k) - cos t_k| on the 1 ms grid", -o.accuracy,
                   -grid.max_error, 0.0, where);
    }
  }
  if (rep.wants("kinematic_pairs")) {
    integ.restart();
    detail::SecondOrder p;
    Eigen::VectorXd z(3);
    z << 1, 0, 0;
    double t = 0;
    const Integrator::Outcome out = integ.advance(p, t, z, two_pi);
    const std::string failure = out == Integrator::Outcome::Reached ? "" : integ.failure();
    auto where = [&] {
      return "theta' = omega, omega' = -theta, E' = omega^2 from (1, 0, 0) over 2 pi, declaring "
             "(theta, omega) a kinematic pair and E a quadrature" +
             (failure.empty() ? "" : ": " + failure);
    };
    rep.holds("kinematic_pairs", "outcome reached", out == Integrator::Outcome::Reached, 1, 0, where);
    rep.near("kinematic_pairs", "theta(2 pi)", 1.0, z(0), o.accuracy, where);
    rep.near("kinematic_pairs", "omega(2 pi)", 0.0, z(1), o.accuracy, where);
    rep.near("kinematic_pairs", "E(2 pi)", two_pi / 2, z(2), o.accuracy * two_pi / 2, where);
  }
  Eigen::VectorXd y;
  double t = 0;
  if (rep.wants("stiff_forced")) {
    detail::Forced p;
    const Integrator::Outcome out = detail::advance_scalar(integ, p, 1, 10.0, t, y);
    const std::string failure = out == Integrator::Outcome::Reached ? "" : integ.failure();
    auto where = [&] {
      return "y' = -50 (y - sin t) + cos t, y(0) = 1, to t = 10 s" +
             (failure.empty() ? "" : ": " + failure);
    };
    rep.holds("stiff_forced", "outcome reached", out == Integrator::Outcome::Reached, 1, 0, where);
    rep.near("stiff_forced", "y(10)", std::sin(10.0) + std::exp(-500.0), y(0), o.accuracy, where);
  }
  if (rep.wants("stop_honoured")) {
    detail::Stopper p;
    const Integrator::Outcome out = detail::advance_scalar(integ, p, 0, 2.0, t, y);
    auto where = [] { return std::string("y' = 1 whose after_step() says Stop once t >= 1"); };
    rep.holds("stop_honoured", "outcome stopped", out == Integrator::Outcome::Stopped, 1, 0, where);
    rep.near("stop_honoured", "t when stopped", p.stopped_at, t, 0.0, where);
    rep.at_least("stop_honoured", "after_step() calls", 1, p.calls, 0, where);
  }
  if (rep.wants("nan_rejected", o.adaptive, "not an adaptive method")) {
    detail::NanBeyondHalf p;
    const Integrator::Outcome out = detail::advance_scalar(integ, p, 0, 1.0, t, y);
    auto where = [] { return std::string("y' = 1, NaN once y > 0.5"); };
    rep.holds("nan_rejected", "no accepted step with a non-finite state",
              !p.saw_nan && y.allFinite(), 1, 0, where);
    rep.holds("nan_rejected", "advance fails (does not reach t_end)",
              out != Integrator::Outcome::Reached, 1, 0, where);
  }
  return rep.result();
}

}  // namespace torsim::testing
