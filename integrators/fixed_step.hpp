// Shared loop of the fixed-step integrators: each advance() to t_end is cut
// into n = ⌈(t_end − t)/dt⌉ equal steps, so every output time and setpoint
// breakpoint is hit exactly and no sliver step is taken.
#pragma once

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>
#include <cmath>
#include <vector>

#include "torsim/integrator.hpp"
#include "torsim/params.hpp"

namespace torsim::integrators {

template <class Stepper>
class FixedStep : public Integrator {
 public:
  static std::vector<ParamSpec> params() {
    return {
        real_param("dt", "s", 1e-4, 1e-9, 1.0, "fixed step size (shortened to hit output times)")};
  }

 protected:
  explicit FixedStep(const ParamSet& p) : dt_(p.real("dt")) {}

 private:
  Outcome do_advance(OdeProblem& p, double& t, Eigen::VectorXd& y, double t_end) override {
    // Odeint's initially_resizer sizes the stepper's buffers once: a new
    // problem of another size gets a fresh stepper (reusing the old buffers
    // was a use-after-free, found by AddressSanitizer in the integrator kit).
    if (y.size() != size_) {
      stepper_ = Stepper();
      size_ = y.size();
    }
    const double span = t_end - t;
    const long n = std::max(1L, static_cast<long>(std::ceil(span / dt_ - 1e-9)));
    const double h = span / static_cast<double>(n);
    auto sys = [&](const Eigen::VectorXd& x, Eigen::VectorXd& dx, double tt) {
      evaluate(p, tt, x, dx);
    };
    const double t0 = t;
    for (long k = 1; k <= n; ++k) {
      stepper_.do_step(sys, y, t, h);
      t = (k == n) ? t_end : t0 + static_cast<double>(k) * h;
      note_step(h);
      if (p.after_step(t, y) == OdeProblem::Verdict::Stop) return Outcome::Stopped;
    }
    return Outcome::Reached;
  }

  double dt_;
  Stepper stepper_;
  Eigen::Index size_ = -1;
};

using Vector = Eigen::VectorXd;
namespace odeint = boost::numeric::odeint;

}  // namespace torsim::integrators
