#include "dopri5.hpp"

#include <algorithm>
#include <sstream>

#include "../adaptive_params.hpp"

namespace torsim::integrators {

namespace odeint = boost::numeric::odeint;

Dopri5::Dopri5(const ParamSet& p)
    : dt_max_(p.real("dt_max")),
      dt_min_(p.real("dt_min")),
      dt_(p.real("dt_initial")),
      atol_(p.real("atol")),
      rtol_(p.real("rtol")),
      controlled_(Checker(atol_, rtol_, 1.0, 1.0), PiAdjuster()) {}

std::vector<ParamSpec> Dopri5::params() {
  return adaptive_params(1e-8, 1e-10);
}

Integrator::Outcome Dopri5::do_advance(OdeProblem& p, double& t, Vector& y, double t_end) {
  auto sys = [&](const Vector& x, Vector& dx, double tt) { evaluate(p, tt, x, dx); };
  // Odeint sizes the stepper's buffers once: a problem of another size gets a
  // fresh one (reusing them overflowed a buffer, found by AddressSanitizer).
  if (y.size() != size_) {
    controlled_ = Controlled(Checker(atol_, rtol_, 1.0, 1.0), PiAdjuster());
    size_ = y.size();
    have_derivative_ = false;
  }
  if (!have_derivative_ || dydt_.size() != y.size()) {
    dydt_.resize(y.size());
    evaluate(p, t, y, dydt_);
    have_derivative_ = true;
  }
  while (t < t_end) {
    bool last = false;
    const double h = trial_step(t, t_end, dt_, dt_max_, last);
    double t_try = t, h_try = h;
    if (controlled_.try_step(sys, y, dydt_, t_try, h_try) == odeint::success) {
      note_step(h);
      t = last ? t_end : t_try;
      // Odeint proposes the next step; a step shortened to land on t_end keeps the old one.
      dt_ = last ? std::max(dt_, h_try) : h_try;
      const OdeProblem::Verdict v = p.after_step(t, y);
      if (v == OdeProblem::Verdict::Stop) return Outcome::Stopped;
      if (v == OdeProblem::Verdict::Projected) evaluate(p, t, y, dydt_);
    } else {
      note_rejection();
      dt_ = h_try;
      if (step_underflow("dopri5", dt_, dt_min_, t)) return Outcome::Failed;
    }
  }
  return Outcome::Reached;
}

}  // namespace torsim::integrators
