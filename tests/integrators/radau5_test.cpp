// The Radau IIA tableau radau5 builds at start: its order conditions and the
// split of A⁻¹ into one real and one complex eigenvalue.
#include "radau5/radau5.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "torsim/detail/lanes.hpp"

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

// The dense output and the Newton predictor (collocate) give, in both
// builds, the bits of the Eigen expression they replaced, entry by entry:
// over a length that leaves a tail after the AVX build's four-entry vectors,
// with signed zeros and weights of both signs. With positive weights every
// term at a zero entry is −0, and only the sum from zero makes it +0.
TEST(Collocation, BothBuildsGiveTheBitsOfTheEigenExpression) {
  if (!lanes::has_avx()) GTEST_SKIP() << "this CPU has no AVX";
  const Eigen::Index n = 33;
  std::array<Eigen::VectorXd, 3> Z;
  for (Eigen::VectorXd& z : Z) z = Eigen::VectorXd::Random(n) * 3.7;
  Z[0](0) = Z[1](0) = Z[2](0) = -0.0;
  Z[1](5) = 1e300;
  Z[2](5) = -1e300;
  const Eigen::VectorXd y = Eigen::VectorXd::Random(n);
  for (const std::array<double, 3> l : {std::array<double, 3>{0.31, 0.77, 1.9},
                                        std::array<double, 3>{0.31, -0.77, 1.9},
                                        std::array<double, 3>{-2.5e-3, 0.0, 7.25}}) {
    const Eigen::VectorXd poly =
        ((Eigen::VectorXd::Zero(n) + l[0] * Z[0]) + l[1] * Z[1]) + l[2] * Z[2];
    const Eigen::VectorXd dense = poly + y;
    for (const Eigen::VectorXd* shift : {static_cast<const Eigen::VectorXd*>(nullptr), &y}) {
      const Eigen::VectorXd& ref = shift != nullptr ? dense : poly;
      Eigen::VectorXd base, avx;
      detail::collocate_baseline(Z, l, shift, base);
      detail::collocate_avx(Z, l, shift, avx);
      ASSERT_EQ(base.size(), n);
      ASSERT_EQ(avx.size(), n);
      const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(n);
      EXPECT_EQ(std::memcmp(base.data(), ref.data(), bytes), 0)
          << "baseline, max |difference| " << (base - ref).cwiseAbs().maxCoeff();
      EXPECT_EQ(std::memcmp(avx.data(), ref.data(), bytes), 0)
          << "AVX, max |difference| " << (avx - ref).cwiseAbs().maxCoeff();
      if (shift == nullptr) {
        EXPECT_FALSE(std::signbit(base(0))) << "baseline: 0 + l·(−0) is +0";
        EXPECT_FALSE(std::signbit(avx(0))) << "AVX: 0 + l·(−0) is +0";
      }
    }
  }
}

}  // namespace
}  // namespace torsim::integrators
