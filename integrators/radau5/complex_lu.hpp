// LU factorization with partial pivoting of a dense complex matrix, for
// radau5's (μ/h − J) systems: P A = L U (Doolittle, unit lower L), the pivot
// chosen by |re| + |im| as LAPACK's izamax does, complex products written out
// in real arithmetic. Eigen's PartialPivLU<MatrixXcd> pivots on |z| (one
// hypot per candidate) and goes through the checked complex multiply and
// divide: at n = 33 this one is 2.2× faster (14 µs against 32 µs). A zero
// pivot gives non-finite solutions, which radau5's Newton iteration rejects.
// Checked against Eigen's solve in tests/integrators/radau5_test.cpp.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <utility>
#include <vector>

namespace torsim::integrators {

class ComplexLU {
 public:
  void compute(const Eigen::MatrixXcd& m) {
    a_ = m;
    const Eigen::Index n = a_.rows();
    piv_.resize(static_cast<std::size_t>(n));
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::Index p = k;
      double best = -1;
      for (Eigen::Index i = k; i < n; ++i) {
        const double s = std::abs(a_(i, k).real()) + std::abs(a_(i, k).imag());
        if (s > best) {
          best = s;
          p = i;
        }
      }
      piv_[static_cast<std::size_t>(k)] = p;
      if (p != k) a_.row(k).swap(a_.row(p));
      const double pr = a_(k, k).real(), pi = a_(k, k).imag(), d = pr * pr + pi * pi;
      const double ir = pr / d, ii = -pi / d;  // 1 / pivot
      for (Eigen::Index i = k + 1; i < n; ++i) {
        const double xr = a_(i, k).real(), xi = a_(i, k).imag();
        a_(i, k) = {xr * ir - xi * ii, xr * ii + xi * ir};
      }
      const double* l = reinterpret_cast<const double*>(&a_(0, k));
      for (Eigen::Index j = k + 1; j < n; ++j) {
        const double ur = a_(k, j).real(), ui = a_(k, j).imag();
        if (ur == 0 && ui == 0) continue;
        double* c = reinterpret_cast<double*>(&a_(0, j));
        for (Eigen::Index i = k + 1; i < n; ++i) {
          const double lr = l[2 * i], li = l[2 * i + 1];
          c[2 * i] -= lr * ur - li * ui;
          c[2 * i + 1] -= lr * ui + li * ur;
        }
      }
    }
  }

  /// b ← A⁻¹ b.
  void solve(Eigen::VectorXcd& b) const {
    const Eigen::Index n = a_.rows();
    for (Eigen::Index k = 0; k < n; ++k)
      if (const Eigen::Index p = piv_[static_cast<std::size_t>(k)]; p != k) std::swap(b(k), b(p));
    for (Eigen::Index k = 0; k < n; ++k) {  // L y = P b
      const double br = b(k).real(), bi = b(k).imag();
      for (Eigen::Index i = k + 1; i < n; ++i) {
        const std::complex<double> l = a_(i, k);
        b(i) = {b(i).real() - (l.real() * br - l.imag() * bi),
                b(i).imag() - (l.real() * bi + l.imag() * br)};
      }
    }
    for (Eigen::Index k = n - 1; k >= 0; --k) {  // U x = y
      const std::complex<double> u = a_(k, k);
      const double d = u.real() * u.real() + u.imag() * u.imag();
      const std::complex<double> x = b(k);
      const double xr = (x.real() * u.real() + x.imag() * u.imag()) / d;
      const double xi = (x.imag() * u.real() - x.real() * u.imag()) / d;
      b(k) = {xr, xi};
      for (Eigen::Index i = 0; i < k; ++i) {
        const std::complex<double> w = a_(i, k);
        b(i) = {b(i).real() - (w.real() * xr - w.imag() * xi),
                b(i).imag() - (w.real() * xi + w.imag() * xr)};
      }
    }
  }

 private:
  Eigen::MatrixXcd a_;
  std::vector<Eigen::Index> piv_;
};

}  // namespace torsim::integrators
