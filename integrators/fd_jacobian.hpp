// The forward-difference Jacobian the implicit integrators share.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace torsim::integrators {

/// J = ∂f/∂y at (t, y) by forward differences, column by column with
/// h_j = √ε max(|y_j|, 1e-3), given f0 = f(t, y); the last `skip` columns (the
/// problem's quadratures, on which f does not depend) are set to zero.
/// `eval(t, y, f)` evaluates the right-hand side; tmp and fx are scratch of size n.
template <class Eval>
void fd_jacobian(Eval&& eval, double t, const Eigen::VectorXd& y, const Eigen::VectorXd& f0,
                 Eigen::Index skip, Eigen::MatrixXd& J, Eigen::VectorXd& tmp, Eigen::VectorXd& fx) {
  const Eigen::Index n = y.size();
  const Eigen::Index cols = n - std::clamp<Eigen::Index>(skip, 0, n);
  const double sq = std::sqrt(std::numeric_limits<double>::epsilon());
  tmp = y;
  for (Eigen::Index j = 0; j < cols; ++j) {
    const double hj = sq * std::max(std::abs(y(j)), 1e-3);
    tmp(j) = y(j) + hj;
    eval(t, tmp, fx);
    J.col(j) = (fx - f0) / hj;
    tmp(j) = y(j);
  }
  J.rightCols(n - cols).setZero();
}

/// ∂f/∂t at (t, y) by a forward difference, given f0 = f(t, y).
template <class Eval>
void fd_time_derivative(Eval&& eval, double t, const Eigen::VectorXd& y, const Eigen::VectorXd& f0,
                        Eigen::VectorXd& ft, Eigen::VectorXd& fx) {
  const double ht = std::sqrt(std::numeric_limits<double>::epsilon()) * std::max(std::abs(t), 1e-3);
  eval(t + ht, y, fx);
  ft = (fx - f0) / ht;
}

}  // namespace torsim::integrators
