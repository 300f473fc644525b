// The machinery the linearly implicit integrators (rodas, ros34pw2) share:
// a finite-difference Jacobian, the factorized iteration matrix, the step
// loop with its error control, and cubic Hermite dense output.
//
// A derived method provides trial(): one step of size h from (t, y), given
// f0 = f(t, y), the Jacobian J, ∂f/∂t (ft) and the factorization of
// M = I/(γ h_M) − J, writing the new state to ynew_ and its error estimate
// to err_. The loop keeps f(t, y) from the end of the previous step (first
// same as last), so a step costs the method's stages plus one evaluation.
//
// Jacobian. J = ∂f/∂y by forward differences, column by column,
// h_j = √ε max(|y_j|, 1e-3), skipping the problem's trailing quadratures
// (their columns are zero); ∂f/∂t likewise when the problem is time-dependent.
// A Rosenbrock method's order needs the exact J at each step (measured on the
// paper run: keeping J for 5 steps multiplies the rejections by ten), so J is
// computed once per accepted step and kept only for the retries of a
// rejected one, with M refactorized for the retry's h.
//
// M is factorized with the problem's kinematic pairs and quadratures
// eliminated (shifted_lu.hpp).
//
// Step control: err = max_i |e_i| / (atol + rtol max(|y_i|, |y_i,new|)),
// h ← h · clamp(0.9 err^(−1/(p̂+1)), 0.2, 5) with p̂ the embedded order, and
// no growth right after a rejection.
//
// Dense output: between accepted steps (t0, y0, f0) and (t1, y1, f1), the
// cubic Hermite interpolant (error O(h⁴), the order of the methods' local
// error or better), so the output grid never limits the step size.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "fd_jacobian.hpp"
#include "shifted_lu.hpp"
#include "torsim/integrator.hpp"
#include "torsim/params.hpp"

namespace torsim::integrators {

class LinearlyImplicit : public Integrator {
 protected:
  /// gamma: the method's diagonal coefficient γ; embedded_order: p̂.
  LinearlyImplicit(const ParamSet& p, double gamma, int embedded_order)
      : gamma_(gamma),
        embedded_order_(embedded_order),
        rtol_(p.real("rtol")),
        atol_(p.real("atol")),
        dt_max_(p.real("dt_max")),
        dt_min_(p.real("dt_min")),
        dt_(p.real("dt_initial")) {}

  /// One trial step of size h from (t, y); sets ynew_ and err_.
  virtual void trial(OdeProblem& p, double t, const Eigen::VectorXd& y, double h) = 0;

  /// Solves M x = b in place.
  void solve(Eigen::VectorXd& b) const { lu_.solve(b); }

  double gamma_;
  int embedded_order_;
  double rtol_, atol_, dt_max_, dt_min_, dt_;
  Eigen::MatrixXd J_;
  Reduction reduction_;  ///< the problem's kinematic pairs and quadratures, eliminated
  ShiftedLU<double> lu_;  ///< of M
  Eigen::VectorXd f0_, f1_, ft_, fx_, tmp_, ynew_, err_, yold_;
  bool time_dependent_ = false;

 private:
  Outcome do_advance(OdeProblem& p, double& t, Eigen::VectorXd& y, double t_end) final {
    return run(p, t, y, t_end, nullptr);
  }
  Outcome do_advance_dense(OdeProblem& p, double& t, Eigen::VectorXd& y, double t_end,
                           OutputGrid& out) final {
    return run(p, t, y, t_end, &out);
  }
  void do_restart() final { f_valid_ = jac_valid_ = false; }

  void resize(const OdeProblem& p, Eigen::Index n) {
    reduction_.setup(n, p.kinematic_pairs(), p.quadratures());
    if (f0_.size() == n) return;
    J_.resize(n, n);
    for (Eigen::VectorXd* v : {&f0_, &f1_, &ft_, &fx_, &tmp_, &ynew_, &err_, &yold_, &fy_})
      v->resize(n);
    f_valid_ = jac_valid_ = false;
  }

  void jacobian(OdeProblem& p, double t, const Eigen::VectorXd& y) {
    auto eval = [&](double tt, const Eigen::VectorXd& yy, Eigen::VectorXd& f) {
      evaluate(p, tt, yy, f);
    };
    fd_jacobian(eval, t, y, f0_, p.quadratures(), J_, tmp_, fx_);
    time_dependent_ = p.time_dependent();
    if (time_dependent_)
      fd_time_derivative(eval, t, y, f0_, ft_, fx_);
    else
      ft_.setZero();
    note_jacobian();
    jac_valid_ = true;
    lu_h_ = 0;
  }

  void factorize(double h) {
    lu_.factorize(reduction_, J_, 1.0 / (gamma_ * h));
    note_factorization();
    lu_h_ = h;
  }

  /// The scaled max-norm of err_; 1e10 (reject) if anything in the trial is
  /// not finite (std::max would silently drop a NaN).
  double error_norm(const Eigen::VectorXd& y) const {
    double e = 0;
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      const double ei =
          std::abs(err_(i)) / (atol_ + rtol_ * std::max(std::abs(y(i)), std::abs(ynew_(i))));
      if (!std::isfinite(ei) || !std::isfinite(ynew_(i))) return 1e10;
      e = std::max(e, ei);
    }
    return e;
  }

  /// Reports the output times in (t0, t1] from the Hermite interpolant.
  void report(OutputGrid& out, double t0, double t1) {
    const double h = t1 - t0;
    for (double tk = out.next(); tk <= t1; tk = out.next()) {
      if (tk == t1) {
        out.report(ynew_);
        continue;
      }
      const double s = (tk - t0) / h, s2 = s * s, s3 = s2 * s;
      const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = 3 * s2 - 2 * s3,
                   h11 = s3 - s2;
      tmp_ = h00 * yold_ + (h10 * h) * f0_ + h01 * ynew_ + (h11 * h) * f1_;
      out.report(tmp_);
    }
  }

  Outcome run(OdeProblem& p, double& t, Eigen::VectorXd& y, double t_end, OutputGrid* out) {
    resize(p, y.size());
    // f(t, y) from the last step is reused only for the same point.
    if (!f_valid_ || t != t_f_ || y != fy_) {
      evaluate(p, t, y, f0_);
      f_valid_ = true;
      jac_valid_ = false;
    }
    bool rejected = false;
    while (t < t_end) {
      bool last = false;
      const double h = trial_step(t, t_end, dt_, dt_max_, last);
      if (!jac_valid_) jacobian(p, t, y);
      if (h != lu_h_) factorize(h);
      trial(p, t, y, h);
      const double e = error_norm(y);
      double factor =
          std::clamp(0.9 * std::pow(std::max(e, 1e-10), -1.0 / (embedded_order_ + 1)), 0.2, 5.0);
      if (e <= 1) {
        note_step(h);
        const double t1 = last ? t_end : t + h;
        yold_ = y;
        y = ynew_;
        if (p.after_step(t1, y) == OdeProblem::Verdict::Stop) {
          t = t1;
          f_valid_ = jac_valid_ = false;
          return Outcome::Stopped;
        }
        ynew_ = y;  // as projected
        evaluate(p, t1, y, f1_);
        if (out) report(*out, t, t1);
        f0_.swap(f1_);
        t = t1;
        t_f_ = t;
        fy_ = y;
        jac_valid_ = false;
        if (rejected) factor = std::min(factor, 1.0);
        rejected = false;
        const double next = h * factor;
        dt_ = last ? std::max(dt_, next) : next;
      } else {
        note_rejection();
        rejected = true;
        dt_ = h * factor;
        if (step_underflow(name(), dt_, dt_min_, t)) return Outcome::Failed;
      }
    }
    return Outcome::Reached;
  }

  /// The method's name for messages.
  virtual const char* name() const = 0;

  bool f_valid_ = false, jac_valid_ = false;
  double lu_h_ = 0, t_f_ = 0;
  Eigen::VectorXd fy_;  ///< the state f0_ belongs to
};

}  // namespace torsim::integrators
