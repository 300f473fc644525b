// LU factorization with partial pivoting of a small dense matrix, real or
// complex, for the implicit integrators' Newton systems (shifted_lu.hpp):
// P A = L U (Doolittle, unit lower L), right-looking, column by column.
//
// Complex matrices keep their real and imaginary parts in two column-major
// arrays, so the updates of a column (a_ij −= l_ik u_kj, i > k) and the
// triangular solves run over contiguous doubles, two lanes at a time, with
// the complex products written out in real arithmetic; the pivot is chosen by
// |re| + |im| as LAPACK's izamax does (|re| for a real matrix). The diagonal's
// reciprocals are kept, so a solve multiplies instead of dividing. At the
// paper hand's 22 components, against Eigen's PartialPivLU (blocked, for
// large matrices) and the interleaved complex LU this replaces, a radau5 step
// spends about half as long in its linear algebra. A zero pivot gives
// non-finite solutions, which the Newton iterations and error estimates
// reject (the step is retried smaller).
//
// Checked against Eigen's LU in tests/integrators/shifted_lu_test.cpp.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <utility>
#include <vector>

namespace torsim::integrators {

template <bool Complex>
class DenseLU {
 public:
  /// An n × n matrix to fill with re()/im() before compute().
  void resize(Eigen::Index n) {
    n_ = n;
    re_.resize(n, n);
    if constexpr (Complex) im_.resize(n, n);
    inv_re_.resize(n);
    if constexpr (Complex) inv_im_.resize(n);
    piv_.resize(static_cast<std::size_t>(n));
  }
  Eigen::Index size() const { return n_; }
  double& re(Eigen::Index i, Eigen::Index j) { return re_(i, j); }
  double& im(Eigen::Index i, Eigen::Index j) { return im_(i, j); }

  /// Factorizes the matrix in place (inlined into each of ShiftedLU's builds).
  [[gnu::always_inline]] void compute() {
    const Eigen::Index n = n_;
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::Index p = k;
      double best = -1;
      for (Eigen::Index i = k; i < n; ++i) {
        double s = std::abs(re_(i, k));
        if constexpr (Complex) s += std::abs(im_(i, k));
        if (s > best) {
          best = s;
          p = i;
        }
      }
      piv_[static_cast<std::size_t>(k)] = p;
      if (p != k) {
        re_.row(k).swap(re_.row(p));
        if constexpr (Complex) im_.row(k).swap(im_.row(p));
      }
      // 1 / pivot, and column k of L.
      double ir, ii = 0;
      if constexpr (Complex) {
        const double pr = re_(k, k), pi = im_(k, k), d = pr * pr + pi * pi;
        ir = pr / d;
        ii = -pi / d;
      } else {
        ir = 1.0 / re_(k, k);
      }
      inv_re_(k) = ir;
      if constexpr (Complex) inv_im_(k) = ii;
      double* lr = &re_(0, k);
      double* li = Complex ? &im_(0, k) : nullptr;
      for (Eigen::Index i = k + 1; i < n; ++i) {
        if constexpr (Complex) {
          const double xr = lr[i], xi = li[i];
          lr[i] = xr * ir - xi * ii;
          li[i] = xr * ii + xi * ir;
        } else {
          lr[i] *= ir;
        }
      }
      // The trailing columns: a_ij −= l_ik u_kj.
      for (Eigen::Index j = k + 1; j < n; ++j) {
        double* cr = &re_(0, j);
        if constexpr (Complex) {
          double* ci = &im_(0, j);
          const double ur = cr[k], ui = ci[k];
          if (ur == 0 && ui == 0) continue;
          for (Eigen::Index i = k + 1; i < n; ++i) {
            cr[i] -= lr[i] * ur - li[i] * ui;
            ci[i] -= lr[i] * ui + li[i] * ur;
          }
        } else {
          const double u = cr[k];
          if (u == 0) continue;
          for (Eigen::Index i = k + 1; i < n; ++i) cr[i] -= lr[i] * u;
        }
      }
    }
  }

  /// b ← A⁻¹ b, b split into real and imaginary parts (bi unused when real).
  [[gnu::always_inline]] void solve(double* __restrict br, double* __restrict bi) const {
    const Eigen::Index n = n_;
    for (Eigen::Index k = 0; k < n; ++k)
      if (const Eigen::Index p = piv_[static_cast<std::size_t>(k)]; p != k) {
        std::swap(br[k], br[p]);
        if constexpr (Complex) std::swap(bi[k], bi[p]);
      }
    // Two columns per pass: b_i ← (b_i − l_ik y_k) − l_i,k+1 y_k+1, the same
    // operations in the same order as one column at a time, with half the
    // passes over b (at this size the loops' set-up costs as much as the
    // arithmetic).
    Eigen::Index k = 0;
    for (; k + 1 < n; k += 2) {  // L y = P b
      const double* __restrict l0r = &re_(0, k);  // b and the factors never overlap
      const double* __restrict l1r = &re_(0, k + 1);
      if constexpr (Complex) {
        const double* __restrict l0i = &im_(0, k);
        const double* __restrict l1i = &im_(0, k + 1);
        const double y0r = br[k], y0i = bi[k];
        const double y1r = br[k + 1] - (l0r[k + 1] * y0r - l0i[k + 1] * y0i);
        const double y1i = bi[k + 1] - (l0r[k + 1] * y0i + l0i[k + 1] * y0r);
        br[k + 1] = y1r;
        bi[k + 1] = y1i;
        for (Eigen::Index i = k + 2; i < n; ++i) {
          br[i] = (br[i] - (l0r[i] * y0r - l0i[i] * y0i)) - (l1r[i] * y1r - l1i[i] * y1i);
          bi[i] = (bi[i] - (l0r[i] * y0i + l0i[i] * y0r)) - (l1r[i] * y1i + l1i[i] * y1r);
        }
      } else {
        const double y0 = br[k];
        const double y1 = br[k + 1] - l0r[k + 1] * y0;
        br[k + 1] = y1;
        for (Eigen::Index i = k + 2; i < n; ++i) br[i] = (br[i] - l0r[i] * y0) - l1r[i] * y1;
      }
    }
    // (the last column, when n is odd, updates nothing below it)
    k = n - 1;
    for (; k >= 1; k -= 2) {  // U x = y
      const double* __restrict u0r = &re_(0, k);
      const double* __restrict u1r = &re_(0, k - 1);
      if constexpr (Complex) {
        const double* __restrict u0i = &im_(0, k);
        const double* __restrict u1i = &im_(0, k - 1);
        const double x0r = br[k] * inv_re_(k) - bi[k] * inv_im_(k);
        const double x0i = br[k] * inv_im_(k) + bi[k] * inv_re_(k);
        br[k] = x0r;
        bi[k] = x0i;
        const double y1r = br[k - 1] - (u0r[k - 1] * x0r - u0i[k - 1] * x0i);
        const double y1i = bi[k - 1] - (u0r[k - 1] * x0i + u0i[k - 1] * x0r);
        const double x1r = y1r * inv_re_(k - 1) - y1i * inv_im_(k - 1);
        const double x1i = y1r * inv_im_(k - 1) + y1i * inv_re_(k - 1);
        br[k - 1] = x1r;
        bi[k - 1] = x1i;
        for (Eigen::Index i = 0; i < k - 1; ++i) {
          br[i] = (br[i] - (u0r[i] * x0r - u0i[i] * x0i)) - (u1r[i] * x1r - u1i[i] * x1i);
          bi[i] = (bi[i] - (u0r[i] * x0i + u0i[i] * x0r)) - (u1r[i] * x1i + u1i[i] * x1r);
        }
      } else {
        const double x0 = br[k] * inv_re_(k);
        br[k] = x0;
        const double x1 = (br[k - 1] - u0r[k - 1] * x0) * inv_re_(k - 1);
        br[k - 1] = x1;
        for (Eigen::Index i = 0; i < k - 1; ++i) br[i] = (br[i] - u0r[i] * x0) - u1r[i] * x1;
      }
    }
    if (k == 0) {  // n odd: x_0 is left
      if constexpr (Complex) {
        const double yr = br[0], yi = bi[0];
        br[0] = yr * inv_re_(0) - yi * inv_im_(0);
        bi[0] = yr * inv_im_(0) + yi * inv_re_(0);
      } else {
        br[0] *= inv_re_(0);
      }
    }
  }

 private:
  Eigen::Index n_ = 0;
  Eigen::MatrixXd re_, im_;
  Eigen::VectorXd inv_re_, inv_im_;
  std::vector<Eigen::Index> piv_;
};

}  // namespace torsim::integrators
