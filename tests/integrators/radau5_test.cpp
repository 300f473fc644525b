// The Radau IIA tableau radau5 builds at start: its order conditions and the
// split of A⁻¹ into one real and one complex eigenvalue.
#include "radau5/radau5.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>


namespace torsim::integrators {
namespace {

TEST(RadauTableau, QuadratureIsExactToDegreeFourAndStagesToDegreeTwo) {
  const RadauTableau& t = RadauTableau::get();
  // B(5): Σ_j b_j c_j^(k−1) = 1/k, k = 1..5, with b the last row (stiffly accurate).
  for (int k = 1; k <= 5; ++k) {
    double s = 0;
    for (int j = 0; j < 3; ++j) s += t.A(2, j) * std::pow(t.c(j), k - 1);
    EXPECT_NEAR(s, 1.0 / k, 1e-14) << "B(" << k << ")";
  }
  // C(3): Σ_j a_ij c_j^(k−1) = c_i^k / k, k = 1..3 (collocation).
  for (int i = 0; i < 3; ++i)
    for (int k = 1; k <= 3; ++k) {
      double s = 0;
      for (int j = 0; j < 3; ++j) s += t.A(i, j) * std::pow(t.c(j), k - 1);
      EXPECT_NEAR(s, std::pow(t.c(i), k) / k, 1e-14) << "C(" << k << ") row " << i;
    }
}

TEST(RadauTableau, TransformationBlockDiagonalizesTheInverse) {
  const RadauTableau& t = RadauTableau::get();
  const Eigen::Matrix3d L = t.Tinv * t.A.inverse() * t.T;
  EXPECT_NEAR(L(0, 1), 0, 1e-12);
  EXPECT_NEAR(L(0, 2), 0, 1e-12);
  EXPECT_NEAR(L(1, 0), 0, 1e-12);
  EXPECT_NEAR(L(2, 0), 0, 1e-12);
  EXPECT_NEAR(L(1, 1), L(2, 2), 1e-12);
  EXPECT_NEAR(L(1, 2), -L(2, 1), 1e-12);
  // The eigenvalues of A in closed form (Hairer & Wanner II, §IV.8):
  // 1/γ = (6 + 81^⅓ − 9^⅓)/30 and α̂ ± iβ̂ with α̂ = (12 − 81^⅓ + 9^⅓)/60,
  // β̂ = √3 (81^⅓ + 9^⅓)/60. With T = [real eigenvector, Re v, Im v], W₂ + iW₃
  // carries the eigenvalue 1/(α̂ + iβ̂) of A⁻¹ (negative imaginary part).
  const double c81 = std::cbrt(81.0), c9 = std::cbrt(9.0);
  EXPECT_NEAR(t.gamma, 30 / (6 + c81 - c9), 1e-12);
  const std::complex<double> ev((12 - c81 + c9) / 60, std::sqrt(3.0) * (c81 + c9) / 60);
  const std::complex<double> mu = 1.0 / ev;
  EXPECT_NEAR(t.mu.real(), mu.real(), 1e-12);
  EXPECT_NEAR(t.mu.imag(), mu.imag(), 1e-12);
}

}  // namespace
}  // namespace torsim::integrators
