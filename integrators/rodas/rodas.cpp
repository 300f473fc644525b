#include "rodas.hpp"

#include <algorithm>
#include <cmath>

#include "../adaptive_params.hpp"

namespace torsim::integrators {
namespace {

// RODAS coefficients (Hairer & Wanner; as in Boost.Odeint's rosenbrock4).
constexpr double kGamma = 0.25;
// d_i = γ_i, the row sums of Γ (d4 < 0: checked against c in the tests).
constexpr double d1 = 0.25, d2 = -0.1043, d3 = 0.1035, d4 = -0.3620000000000023e-01;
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

Rodas::Rodas(const ParamSet& p) : LinearlyImplicit(p, kGamma, 3) {}

std::vector<ParamSpec> Rodas::params() {
  return adaptive_params(1e-6, 1e-9);
}

void Rodas::trial(OdeProblem& p, double t, const Eigen::VectorXd& y, double h) {
  if (g_[0].size() != y.size())
    for (Eigen::VectorXd& g : g_) g.resize(y.size());
  auto& g = g_;
  const bool td = time_dependent_;
  auto stage = [&](Eigen::VectorXd& out, double d) {  // out ← M⁻¹(out + h d ∂f/∂t)
    if (td) out += (h * d) * ft_;
    solve(out);
  };
  g[0] = f0_;
  stage(g[0], d1);
  tmp_ = y + a21 * g[0];
  evaluate(p, t + c2 * h, tmp_, fx_);
  g[1] = fx_ + (c21 / h) * g[0];
  stage(g[1], d2);
  tmp_ = y + a31 * g[0] + a32 * g[1];
  evaluate(p, t + c3 * h, tmp_, fx_);
  g[2] = fx_ + (c31 * g[0] + c32 * g[1]) / h;
  stage(g[2], d3);
  tmp_ = y + a41 * g[0] + a42 * g[1] + a43 * g[2];
  evaluate(p, t + c4 * h, tmp_, fx_);
  g[3] = fx_ + (c41 * g[0] + c42 * g[1] + c43 * g[2]) / h;
  stage(g[3], d4);
  tmp_ = y + a51 * g[0] + a52 * g[1] + a53 * g[2] + a54 * g[3];
  evaluate(p, t + h, tmp_, fx_);
  g[4] = fx_ + (c51 * g[0] + c52 * g[1] + c53 * g[2] + c54 * g[3]) / h;
  solve(g[4]);
  tmp_ += g[4];
  evaluate(p, t + h, tmp_, fx_);
  err_ = fx_ + (c61 * g[0] + c62 * g[1] + c63 * g[2] + c64 * g[3] + c65 * g[4]) / h;
  solve(err_);
  ynew_ = tmp_ + err_;
}

}  // namespace torsim::integrators
