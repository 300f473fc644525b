#include "radau5.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "../adaptive_params.hpp"
#include "../fd_jacobian.hpp"

namespace torsim::integrators {

const RadauTableau& RadauTableau::get() {
  static const RadauTableau tab = [] {
    RadauTableau r;
    const double s6 = std::sqrt(6.0);
    r.c << (4 - s6) / 10, (4 + s6) / 10, 1;
    // Radau IIA, s = 3 (Hairer & Wanner II, Table 5.6).
    r.A << (88 - 7 * s6) / 360, (296 - 169 * s6) / 1800, (-2 + 3 * s6) / 225,  //
        (296 + 169 * s6) / 1800, (88 + 7 * s6) / 360, (-2 - 3 * s6) / 225,     //
        (16 - s6) / 36, (16 + s6) / 36, 1.0 / 9;
    // A⁻¹ = T Λ T⁻¹ with T = [real eigenvector, Re v, Im v] of A⁻¹.
    const Eigen::Matrix3d Ainv = r.A.inverse();
    Eigen::EigenSolver<Eigen::Matrix3d> es(Ainv);
    int real = -1, cplx = -1;
    for (int k = 0; k < 3; ++k) {
      const double im = es.eigenvalues()(k).imag();
      if (std::abs(im) < 1e-12)
        real = k;
      else if (im > 0)
        cplx = k;
    }
    if (real < 0 || cplx < 0) throw std::logic_error("radau5: unexpected spectrum of A^-1");
    r.T.col(0) = es.eigenvectors().col(real).real();
    r.T.col(1) = es.eigenvectors().col(cplx).real();
    r.T.col(2) = es.eigenvectors().col(cplx).imag();
    r.Tinv = r.T.inverse();
    const Eigen::Matrix3d L = r.Tinv * Ainv * r.T;  // diag(γ, [[α, β], [−β, α]])
    r.gamma = L(0, 0);
    r.mu = {L(1, 1), L(2, 1)};
    const double s = 1.0 / 3;
    r.e << -(13 + 7 * s6) * s, (-13 + 7 * s6) * s, -s;  // Eq. (8.20)
    return r;
  }();
  return tab;
}

Radau5::Radau5(const ParamSet& p)
    : tab_(RadauTableau::get()),
      dt_max_(p.real("dt_max")),
      dt_min_(p.real("dt_min")),
      dt_(p.real("dt_initial")),
      jac_theta_(p.real("jacobian_theta")),
      nit_(static_cast<int>(p.integer("newton_iterations"))),
      keep_lo_(p.real("keep_step_min")),
      keep_hi_(p.real("keep_step_max")) {
  // The tolerances as RADAU5 applies them (see the header).
  const double rtol = p.real("rtol"), atol = p.real("atol");
  rtol_ = 0.1 * std::pow(rtol, 2.0 / 3.0);
  atol_ = rtol_ * atol / rtol;
  const double eps = std::numeric_limits<double>::epsilon();
  fnewt_ = std::max(10 * eps / rtol_, std::min(0.03, std::sqrt(rtol_)));
}

std::vector<ParamSpec> Radau5::params() {
  std::vector<ParamSpec> s = adaptive_params(1e-6, 1e-9, 0.5);
  s.push_back(real_param("jacobian_theta", "1", 0.1, 0, 1,
                         "keep the Jacobian after a step whose Newton contraction is at most "
                         "this (larger: fewer Jacobians, slower Newton)"));
  s.push_back(integer_param("newton_iterations", "1", 7, 2, 50,
                            "Newton iterations per step before the step is retried smaller"));
  s.push_back(real_param("keep_step_min", "1", 1.0, 0.1, 1,
                         "keep the step (and its factorizations) when the proposed one is "
                         "between keep_step_min and keep_step_max times it"));
  s.push_back(real_param("keep_step_max", "1", 3, 1, 10, "see keep_step_min"));
  return s;
}

void Radau5::resize(const OdeProblem& p, Eigen::Index n) {
  reduction_.setup(n, p.kinematic_pairs(), p.quadratures());
  if (n_ == n) return;
  n_ = n;
  J_.resize(n, n);
  for (auto* a : {&Z_, &W_, &F_, &Zold_})
    for (Eigen::VectorXd& v : *a) v.setZero(n);
  for (Eigen::VectorXd* v : {&f0_, &fx_, &tmp_, &scal_, &cont_, &ynew_, &yold_, &fy_})
    v->setZero(n);
  c2_.setZero(n);
  f_valid_ = jac_valid_ = have_poly_ = false;
}

void Radau5::hold_branches(OdeProblem& p, double t, const Eigen::VectorXd& y) {
  p.switching(t, y, g0_.data());
  for (int k = 0; k < nsw_; ++k) branch_[static_cast<std::size_t>(k)] = g0_(k) > 0 ? 1 : -1;
  p.hold(branch_);
}

double Radau5::locate_switch(OdeProblem& p, double t, double h) {
  // Illinois: the secant root of the earliest-crossing function between a
  // point where none is crossed (lo) and one where some is (hi); an end kept
  // twice in a row has its values halved.
  double lo = 0, hi = 1, scale_lo = 1, scale_hi = 1;
  gs_ = g0_;  // g at lo
  int kept = 0;  // +1: hi was kept last, −1: lo
  const double tol = 1e-9;
  for (int it = 0; it < 100 && hi - lo > tol; ++it) {
    double s = hi;
    for (int k = 0; k < nsw_; ++k) {
      if (!crossed(k, g1_(k))) continue;
      const double a = scale_lo * gs_(k), b = scale_hi * g1_(k);
      const double sk = lo + (hi - lo) * (a / (a - b));
      if (sk < s) s = sk;
    }
    if (!(s > lo && s < hi)) s = 0.5 * (lo + hi);
    interpolate(s, tmp_);
    p.switching(t + s * h, tmp_, gt_.data());
    bool any = false;
    for (int k = 0; k < nsw_; ++k) any = any || crossed(k, gt_(k));
    if (any) {
      hi = s;
      g1_ = gt_;
      if (kept == -1) scale_lo *= 0.5;
      kept = -1;
      scale_hi = 1;
    } else {
      lo = s;
      gs_ = gt_;
      if (kept == 1) scale_hi *= 0.5;
      kept = 1;
      scale_lo = 1;
    }
  }
  return hi;
}

void Radau5::jacobian(OdeProblem& p, double t, const Eigen::VectorXd& y) {
  auto eval = [&](double tt, const Eigen::VectorXd& yy, Eigen::VectorXd& f) {
    evaluate(p, tt, yy, f);
  };
  fd_jacobian(eval, t, y, f0_, p.quadratures(), J_, tmp_, fx_);
  note_jacobian();
  jac_valid_ = fresh_jac_ = true;
  lu_h_ = 0;
}

void Radau5::factorize(double h) {
  lu1_.factorize(reduction_, J_, tab_.gamma / h);
  lu2_.factorize(reduction_, J_, tab_.mu / h);
  note_factorization();
  lu_h_ = h;
}

double Radau5::rms(const Eigen::VectorXd& v) const {
  return std::sqrt((v.array() / scal_.array()).square().mean());
}

std::array<double, 3> Radau5::lagrange(double s) const {
  // Lagrange basis on the nodes {0, c1, c2, 1}; node 0 carries Z = 0.
  const Eigen::Vector3d& c = tab_.c;
  std::array<double, 3> l;
  for (int i = 0; i < 3; ++i) {
    l[static_cast<std::size_t>(i)] = s / c(i);
    for (int j = 0; j < 3; ++j)
      if (j != i) l[static_cast<std::size_t>(i)] *= (s - c(j)) / (c(i) - c(j));
  }
  return l;
}

void collocate(const std::array<Eigen::VectorXd, 3>& Z, const std::array<double, 3>& l,
               const Eigen::VectorXd* y, Eigen::VectorXd& out) {
  const Eigen::Index n = Z[0].size();
  out = ((Eigen::VectorXd::Zero(n) + l[0] * Z[0]) + l[1] * Z[1]) + l[2] * Z[2];
  if (y != nullptr) out += *y;
}

void Radau5::poly(const std::array<Eigen::VectorXd, 3>& Z, double s, Eigen::VectorXd& out) const {
  collocate(Z, lagrange(s), nullptr, out);
}

void Radau5::interpolate(double s, Eigen::VectorXd& out) const {
  collocate(Z_, lagrange(s), &yold_, out);
}

bool Radau5::newton(OdeProblem& p, double t, const Eigen::VectorXd& y, double h, double& h_retry) {
  const Eigen::Vector3d& c = tab_.c;
  const Eigen::Matrix3d& T = tab_.T;
  const Eigen::Matrix3d& Ti = tab_.Tinv;
  const double eps = std::numeric_limits<double>::epsilon();
  for (int k = 0; k < 3; ++k) {
    W_[k] = Ti(k, 0) * Z_[0] + Ti(k, 1) * Z_[1] + Ti(k, 2) * Z_[2];
  }
  newt_ = 0;
  faccon_ = std::pow(std::max(faccon_, eps), 0.8);
  theta_ = std::abs(jac_theta_);
  double dynold = 0;
  while (true) {
    if (newt_ >= nit_) {
      h_retry = 0.5 * h;
      return false;
    }
    for (int k = 0; k < 3; ++k) {
      tmp_ = y + Z_[k];
      evaluate(p, t + c(k) * h, tmp_, F_[k]);
    }
    // Right-hand sides in W coordinates, then the two linear systems.
    fx_ = Ti(0, 0) * F_[0] + Ti(0, 1) * F_[1] + Ti(0, 2) * F_[2] - (tab_.gamma / h) * W_[0];
    lu1_.solve(fx_);
    const std::complex<double> muh = tab_.mu / h;
    const double mr = muh.real(), mi = muh.imag();
    for (Eigen::Index i = 0; i < n_; ++i) {
      const double g2 = Ti(1, 0) * F_[0](i) + Ti(1, 1) * F_[1](i) + Ti(1, 2) * F_[2](i);
      const double g3 = Ti(2, 0) * F_[0](i) + Ti(2, 1) * F_[1](i) + Ti(2, 2) * F_[2](i);
      // (g2 + i g3) − μ/h (W₂ + i W₃), the product written out: GCC's
      // complex multiply calls libgcc's __muldc3 here.
      const double w2 = W_[1](i), w3 = W_[2](i);
      c2_(i) = std::complex<double>(g2 - (mr * w2 - mi * w3), g3 - (mr * w3 + mi * w2));
    }
    lu2_.solve(c2_);
    ++newt_;
    double dyno = 0;
    for (Eigen::Index i = 0; i < n_; ++i) {
      const double d1 = fx_(i), d2 = c2_(i).real(), d3 = c2_(i).imag();
      W_[0](i) += d1;
      W_[1](i) += d2;
      W_[2](i) += d3;
      const double s2 = scal_(i) * scal_(i);
      dyno += (d1 * d1 + d2 * d2 + d3 * d3) / s2;
    }
    dyno = std::sqrt(dyno / static_cast<double>(3 * n_));
    if (newt_ >= 2 && newt_ < nit_) {
      theta_ = dyno / dynold;
      if (theta_ < 0.99) {
        faccon_ = theta_ / (1 - theta_);
        const double dyth = faccon_ * dyno * std::pow(theta_, nit_ - 1 - newt_) / fnewt_;
        if (dyth >= 1) {  // too slow: retry with a smaller step
          const double qnewt = std::clamp(dyth, 1e-4, 20.0);
          h_retry = h * 0.8 * std::pow(qnewt, -1.0 / (4 + nit_ - 1 - newt_));
          return false;
        }
      } else {  // diverging
        h_retry = 0.5 * h;
        return false;
      }
    }
    dynold = std::max(dyno, eps);
    for (int k = 0; k < 3; ++k) Z_[k] = T(k, 0) * W_[0] + T(k, 1) * W_[1] + T(k, 2) * W_[2];
    if (faccon_ * dyno <= fnewt_) return true;
  }
}

Integrator::Outcome Radau5::run(OdeProblem& p, double& t, Eigen::VectorXd& y, double t_end,
                                OutputGrid* out) {
  resize(p, y.size());
  if (nsw_ != p.switches()) {
    nsw_ = p.switches();
    branch_.assign(static_cast<std::size_t>(nsw_), 0);
    for (Eigen::VectorXd* v : {&g0_, &g1_, &gs_, &gt_}) v->setZero(nsw_);
    f_valid_ = false;
  }
  if (!f_valid_ || t != t_f_ || y != fy_) {
    if (nsw_ > 0) hold_branches(p, t, y);
    evaluate(p, t, y, f0_);
    f_valid_ = true;
    jac_valid_ = have_poly_ = false;
    first_ = true;
    faccon_ = 1;
  }
  scal_ = atol_ + rtol_ * y.array().abs();
  const Eigen::Vector3d& c = tab_.c;
  const double safe = 0.9, cfac = safe * (1 + 2 * nit_);
  bool rejected = false;
  while (t < t_end) {
    bool last = false;
    const double h = trial_step(t, t_end, dt_, dt_max_, last);
    if (!jac_valid_) jacobian(p, t, y);
    if (h != lu_h_) factorize(h);
    // Starting values: the last step's collocation polynomial, extrapolated.
    if (have_poly_) {
      const double r = h / h_old_;
      for (int k = 0; k < 3; ++k) {
        poly(Zold_, 1 + c(k) * r, Z_[k]);
        Z_[k] -= Zold_[2];
      }
    } else {
      for (Eigen::VectorXd& z : Z_) z.setZero();
    }
    double h_retry = h;
    if (!newton(p, t, y, h, h_retry)) {
      note_rejection();
      rejected = true;
      dt_ = h_retry;
      if (!fresh_jac_) jac_valid_ = false;
      if (step_underflow("radau5", dt_, dt_min_, t)) return Outcome::Failed;
      continue;
    }
    // Error estimate, Eq. (8.20).
    const Eigen::Vector3d& e = tab_.e;
    fx_ = (e(0) * Z_[0] + e(1) * Z_[1] + e(2) * Z_[2]) / h;
    cont_ = f0_ + fx_;
    lu1_.solve(cont_);
    double err = std::max(rms(cont_), 1e-10);
    if (err >= 1 && (first_ || rejected)) {
      tmp_ = y + cont_;
      evaluate(p, t, tmp_, cont_);
      cont_ += fx_;
      lu1_.solve(cont_);
      err = std::max(rms(cont_), 1e-10);
    }
    if (!std::isfinite(err)) err = 1e10;
    const double fac = std::min(safe, cfac / (newt_ + 2 * nit_));
    const double quot = std::clamp(std::pow(err, 0.25) / fac, 0.125, 5.0);
    double h_new = h / quot;
    if (err < 1) {
      double t1 = last ? t_end : t + h;
      ynew_ = y + Z_[2];
      yold_ = y;
      bool event = false;
      if (nsw_ > 0) {  // a switch inside the step: cut it there
        p.switching(t1, ynew_, g1_.data());
        for (int k = 0; k < nsw_; ++k) event = event || crossed(k, g1_(k));
        if (event) {
          const double s = locate_switch(p, t, h);
          if (s < 1) {
            interpolate(s, ynew_);
            t1 = t + s * h;
            last = false;
          }
        }
      }
      note_step(event ? t1 - t : h);
      y = ynew_;
      if (p.after_step(t1, y) == OdeProblem::Verdict::Stop) {
        t = t1;
        f_valid_ = jac_valid_ = have_poly_ = false;
        return Outcome::Stopped;  // no sample from a step that ended the run
      }
      // Dense output from this step's collocation polynomial.
      if (out) {
        for (double tk = out->next(); tk <= t1; tk = out->next()) {
          if (tk == t1) {
            out->report(y);  // as after_step() left it
            continue;
          }
          interpolate((tk - t) / h, tmp_);  // y_old + the collocation polynomial at tk
          out->report(tmp_);
        }
      }
      if (event) {  // the laws that switched take their other branch
        note_event();
        for (int k = 0; k < nsw_; ++k)
          if (crossed(k, g1_(k))) branch_[static_cast<std::size_t>(k)] *= -1;
        // A switch that keeps coming back within a hair of the last one (a
        // state grazing its surface): let the laws follow the state for a step.
        short_events_ = t1 - t < 1e-6 * h ? short_events_ + 1 : 0;
        if (short_events_ >= 3) std::fill(branch_.begin(), branch_.end(), 0);
        p.hold(branch_);
      } else if (short_events_ >= 3) {
        short_events_ = 0;
        hold_branches(p, t1, y);
      }
      if (nsw_ > 0) g0_ = g1_;
      evaluate(p, t1, y, f0_);
      t = t1;
      t_f_ = t;
      fy_ = y;
      std::swap(Zold_, Z_);
      h_old_ = h;
      have_poly_ = !event;
      if (event) jac_valid_ = false;  // J of the other branch
      first_ = false;
      fresh_jac_ = false;
      scal_ = atol_ + rtol_ * y.array().abs();
      if (rejected) h_new = std::min(h_new, h);
      rejected = false;
      h_new = std::min(h_new, dt_max_);
      const double qt = h_new / h;
      const bool keep_jac = theta_ <= jac_theta_;
      if (!keep_jac) jac_valid_ = false;
      if (after_event_) {  // the first step a switch's transient allowed
        h_event_ = h;
        after_event_ = false;
      }
      // Keep the step (and the factorizations) while the proposed one is
      // within [keep_step_min, keep_step_max] times it.
      dt_ = keep_jac && qt >= keep_lo_ && qt <= keep_hi_ ? h : h_new;
      if (last) dt_ = std::max(dt_, h);
      // After a switch, the new branch's transient (a slider's damper taking
      // up its slip) wants short steps: start from the first step the last
      // switch's transient accepted rather than from a cascade of rejections.
      if (event && h_event_ > 0) dt_ = std::min(dt_, h_event_);
      if (event) after_event_ = true;
    } else {
      note_rejection();
      rejected = true;
      dt_ = first_ ? 0.1 * h : h_new;
      if (!fresh_jac_) jac_valid_ = false;
      if (step_underflow("radau5", dt_, dt_min_, t)) return Outcome::Failed;
    }
  }
  return Outcome::Reached;
}

}  // namespace torsim::integrators
