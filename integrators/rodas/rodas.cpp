#include "rodas.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "../adaptive_params.hpp"

namespace torsim::integrators {
namespace {

// RODAS coefficients (Hairer & Wanner; as in Boost.Odeint's rosenbrock4).
constexpr double kGamma = 0.25;
constexpr double d1 = 0.25, d2 = -0.1043, d3 = 0.1035, d4 = 0.3620000000000023e-01;
constexpr double c2 = 0.386, c3 = 0.21, c4 = 0.63;
constexpr double c21 = -0.5668800000000000e+01, a21 = 0.1544000000000000e+01;
constexpr double c31 = -0.2430093356833875e+01, c32 = -0.2063599157091915e+00;
constexpr double a31 = 0.9466785280815826e+00, a32 = 0.2557011698983284e+00;
constexpr double c41 = -0.1073529058151375e+00, c42 = -0.9594562251023355e+01,
                 c43 = -0.2047028614809616e+02;
constexpr double a41 = 0.3314825187068521e+01, a42 = 0.2896124015972201e+01,
                 a43 = 0.9986419139977817e+00;
constexpr double c51 = 0.7496443313967647e+01, c52 = -0.1024680431464352e+02,
                 c53 = -0.3399990352819905e+02, c54 = 0.1170890893206160e+02;
constexpr double a51 = 0.1221224509226641e+01, a52 = 0.6019134481288629e+01,
                 a53 = 0.1253708332932087e+02, a54 = -0.6878860361058950e+00;
constexpr double c61 = 0.8083246795921522e+01, c62 = -0.7981132988064893e+01,
                 c63 = -0.3152159432874371e+02, c64 = 0.1631930543123136e+02,
                 c65 = -0.6058818238834054e+01;

}  // namespace

Rodas::Rodas(const ParamSet& p)
    : rtol_(p.real("rtol")),
      atol_(p.real("atol")),
      dt_max_(p.real("dt_max")),
      dt_min_(p.real("dt_min")),
      dt_(p.real("dt_initial")) {}

std::vector<ParamSpec> Rodas::params() {
  return adaptive_params(1e-6, 1e-9);
}

void Rodas::resize(Eigen::Index n) {
  if (f0_.size() == n) return;
  J_.resize(n, n);
  W_.resize(n, n);
  for (Eigen::VectorXd* v : {&f0_, &ft_, &fx_, &tmp_, &ynew_, &err_}) v->resize(n);
  for (Eigen::VectorXd& g : g_) g.resize(n);
}

void Rodas::step(OdeProblem& p, double t, const Eigen::VectorXd& y, double h) {
  const Eigen::Index n = y.size();
  const double sq = std::sqrt(std::numeric_limits<double>::epsilon());
  // Jacobian and ∂f/∂t by forward differences.
  evaluate(p, t, y, f0_);
  tmp_ = y;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double hj = sq * std::max(std::abs(y(j)), 1e-3);
    tmp_(j) = y(j) + hj;
    evaluate(p, t, tmp_, fx_);
    J_.col(j) = (fx_ - f0_) / hj;
    tmp_(j) = y(j);
  }
  const double ht = sq * std::max(std::abs(t), 1e-3);
  evaluate(p, t + ht, y, fx_);
  ft_ = (fx_ - f0_) / ht;

  W_ = -J_;
  W_.diagonal().array() += 1.0 / (kGamma * h);
  lu_.compute(W_);
  auto& g = g_;
  g[0] = lu_.solve(f0_ + h * d1 * ft_);
  tmp_ = y + a21 * g[0];
  evaluate(p, t + c2 * h, tmp_, fx_);
  g[1] = lu_.solve(fx_ + h * d2 * ft_ + c21 / h * g[0]);
  tmp_ = y + a31 * g[0] + a32 * g[1];
  evaluate(p, t + c3 * h, tmp_, fx_);
  g[2] = lu_.solve(fx_ + h * d3 * ft_ + (c31 * g[0] + c32 * g[1]) / h);
  tmp_ = y + a41 * g[0] + a42 * g[1] + a43 * g[2];
  evaluate(p, t + c4 * h, tmp_, fx_);
  g[3] = lu_.solve(fx_ + h * d4 * ft_ + (c41 * g[0] + c42 * g[1] + c43 * g[2]) / h);
  tmp_ = y + a51 * g[0] + a52 * g[1] + a53 * g[2] + a54 * g[3];
  evaluate(p, t + h, tmp_, fx_);
  g[4] = lu_.solve(fx_ + (c51 * g[0] + c52 * g[1] + c53 * g[2] + c54 * g[3]) / h);
  tmp_ += g[4];
  evaluate(p, t + h, tmp_, fx_);
  err_ = lu_.solve(fx_ + (c61 * g[0] + c62 * g[1] + c63 * g[2] + c64 * g[3] + c65 * g[4]) / h);
  ynew_ = tmp_ + err_;
}

Integrator::Outcome Rodas::do_advance(OdeProblem& p, double& t, Eigen::VectorXd& y, double t_end) {
  resize(y.size());
  bool rejected = false;
  while (t < t_end) {
    bool last = false;
    const double h = trial_step(t, t_end, dt_, dt_max_, last);
    step(p, t, y, h);
    double e = 0;
    for (Eigen::Index i = 0; i < y.size(); ++i)
      e = std::max(
          e, std::abs(err_(i)) / (atol_ + rtol_ * std::max(std::abs(y(i)), std::abs(ynew_(i)))));
    if (!std::isfinite(e)) e = 1e10;
    double factor = std::clamp(0.9 * std::pow(std::max(e, 1e-10), -0.25), 0.2, 5.0);
    if (e <= 1) {
      note_step(h);
      y = ynew_;
      t = last ? t_end : t + h;
      if (rejected) factor = std::min(factor, 1.0);
      rejected = false;
      const double next = h * factor;
      dt_ = last ? std::max(dt_, next) : next;
      if (p.after_step(t, y) == OdeProblem::Verdict::Stop) return Outcome::Stopped;
    } else {
      note_rejection();
      rejected = true;
      dt_ = h * factor;
      if (step_underflow("rodas", dt_, dt_min_, t)) return Outcome::Failed;
    }
  }
  return Outcome::Reached;
}

}  // namespace torsim::integrators
