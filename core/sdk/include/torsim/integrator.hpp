// Interface of a time integrator, and of the problem it integrates.
//
// An integrator knows nothing of the hand: it advances an OdeProblem, a
// first-order system y' = f(t, y), from t to a target time, exactly reaching
// it. After every accepted step it calls OdeProblem::after_step(), which may
// project the state (the quaternion's norm) or ask it to stop (contact lost,
// non-finite state).
//
// An implementation must provide do_advance(); it calls evaluate() for each
// right-hand side (so the base counts them), note_step()/note_rejection() for
// its statistics, and must honour after_step()'s verdict. An adaptive one
// also overrides do_restart() to forget its history after a discontinuity.
// One that locates switches (a problem whose right-hand side is piecewise
// smooth: OdeProblem::switches()) holds each law on one branch for a whole
// step, ends the step where a switching function changes sign and calls
// note_event(); one that does not simply never holds a branch (the problem
// then evaluates each law on the branch its state is in, as without switches).
// One with dense output overrides do_advance_dense() to report the output
// times that fall inside its steps from its interpolant, so that the output
// grid does not cap its step size; without it, the base steps to each output
// time in turn. How to check one: the convergence-order test
// (tests/sdk/integrators_test.cpp), the dense-output accuracy test, and the
// accuracy check against a tight reference.
#pragma once

#include <Eigen/Core>
#include <cstdio>
#include <span>
#include <string>

#include "torsim/plugin_object.hpp"

namespace torsim {

/// Two components of a problem's state with y'_position = y_velocity exactly
/// (a joint angle and its rate, a coordinate and its velocity).
struct KinematicPair {
  int position = 0, velocity = 0;
};

class TORSIM_API OdeProblem {
 public:
  enum class Verdict { Continue, Projected, Stop };
  virtual ~OdeProblem();
  virtual void derivative(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dydt) = 0;
  /// Called after each accepted step; may change y (then returns Projected).
  virtual Verdict after_step(double t, Eigen::VectorXd& y) = 0;
  /// False when f does not depend on t explicitly (an implicit method then
  /// skips ∂f/∂t). Default: true.
  virtual bool time_dependent() const { return true; }
  /// How many trailing components of y no right-hand side depends on
  /// (running integrals such as dissipated energy); an implicit method may
  /// skip their Jacobian columns. Default: 0.
  virtual int quadratures() const { return 0; }
  /// Components whose derivative is another component, exactly (no position
  /// twice, no velocity that is also a position, none a quadrature): an
  /// implicit method may eliminate the positions from its Newton systems,
  /// since σΔp − Δv = r_p gives Δp (integrators/shifted_lu.hpp). Default: none.
  virtual std::span<const KinematicPair> kinematic_pairs() const { return {}; }

  // Piecewise-smooth right-hand sides (a slider that sticks or slips). f has
  // `switches()` switching functions g_k(t, y), continuous in y; law k takes
  // its active branch where g_k > 0 and its other where g_k < 0, and f is
  // smooth on either side but not across g_k = 0. An integrator that locates
  // switches holds every law on a branch for a step (hold(): the branch the
  // step starts on), so that the step's stages see a smooth f (each branch
  // continued beyond its surface), and ends the step where a g_k changes
  // sign: a step never straddles a kink. Holding the branch g's sign gives
  // must not change f at all (f with held branches equals f without, where
  // each held branch is its state's).
  /// How many switching functions f has. Default: 0 (f smooth).
  virtual int switches() const { return 0; }
  /// g_k(t, y) for k < switches() into g.
  virtual void switching(double /*t*/, const Eigen::VectorXd& /*y*/, double* /*g*/) {}
  /// Holds law k on its active branch (branch[k] = +1), its other (−1), or
  /// on the branch its state is in at each evaluation (0: as without holds).
  virtual void hold(std::span<const signed char> /*branch*/) {}
};

/// The output times a run records, in increasing order. An integrator with
/// dense output reports those inside its steps from its interpolant.
class TORSIM_API OutputGrid {
 public:
  virtual ~OutputGrid();
  /// The next output time still to report; +∞ when none is left in reach.
  virtual double next() const = 0;
  /// Receives the state at next() and moves on to the following time.
  virtual void report(const Eigen::VectorXd& y) = 0;
};

class TORSIM_API Integrator : public PluginObject {
 public:
  static constexpr PluginKind kKind = PluginKind::Integrator;
  struct Stats {
    long steps = 0;           ///< accepted steps
    long rejected = 0;        ///< rejected trial steps
    long evaluations = 0;     ///< right-hand-side evaluations
    long jacobians = 0;       ///< Jacobians formed (implicit methods)
    long factorizations = 0;  ///< LU factorizations of the iteration matrices
    long events = 0;          ///< steps ended at a switch (OdeProblem::switches())
    double min_dt = 0, max_dt = 0;
  };
  enum class Outcome { Reached, Stopped, Failed };

  /// Advances (t, y) to t_end. Returns Reached (t == t_end), Stopped (the
  /// problem's after_step() said so) or Failed (see failure()).
  Outcome advance(OdeProblem& problem, double& t, Eigen::VectorXd& y, double t_end);
  /// Like advance(), and reports the state at every output time of `out`
  /// that is ≤ t_end (interpolated by an integrator with dense output).
  Outcome advance(OdeProblem& problem, double& t, Eigen::VectorXd& y, double t_end,
                  OutputGrid& out);
  /// Forget step history (call after a discontinuity of the right-hand side).
  void restart() { do_restart(); }
  const Stats& stats() const { return stats_; }
  const std::string& failure() const { return failure_; }

 protected:
  void evaluate(OdeProblem& p, double t, const Eigen::VectorXd& y, Eigen::VectorXd& dydt) {
    ++stats_.evaluations;
    p.derivative(t, y, dydt);
  }
  void note_step(double dt);
  void note_rejection() { ++stats_.rejected; }
  void note_jacobian() { ++stats_.jacobians; }
  void note_factorization() { ++stats_.factorizations; }
  void note_event() { ++stats_.events; }
  Outcome fail(std::string why) {
    failure_ = std::move(why);
    return Outcome::Failed;
  }
  /// For adaptive methods: the trial step from t towards t_end given the
  /// proposed step h (capped at h_max); `last` is set when it lands on t_end
  /// (a step that would leave a sliver under 1e-3 h is stretched to t_end).
  static double trial_step(double t, double t_end, double h, double h_max, bool& last) {
    double s = h < h_max ? h : h_max;
    last = t + s >= t_end * (1 - 1e-15) || t_end - (t + s) < 1e-3 * s;
    return last ? t_end - t : s;
  }
  /// For adaptive methods: Failed with a message if the step fell below dt_min.
  bool step_underflow(const char* method, double dt, double dt_min, double t) {
    if (dt >= dt_min) return false;
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s: step size %.3g s fell below dt_min = %.3g s at t = %.9g",
                  method, dt, dt_min, t);
    failure_ = buf;
    return true;
  }

 private:
  PluginKind do_kind() const final { return kKind; }
  virtual Outcome do_advance(OdeProblem& problem, double& t, Eigen::VectorXd& y, double t_end) = 0;
  virtual void do_restart() {}
  /// Default: do_advance() to each output time in turn, then to t_end.
  virtual Outcome do_advance_dense(OdeProblem& problem, double& t, Eigen::VectorXd& y, double t_end,
                                   OutputGrid& out);
  Stats stats_;
  std::string failure_;
};

}  // namespace torsim
