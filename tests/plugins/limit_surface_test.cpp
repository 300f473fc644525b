// The exact limit surface of a circular patch (plugins/tangential/
// elasto_plastic/limit_surface.hpp): its ends are the pure motions, its
// points the patch integrals (against an independent quadrature about the
// patch's centre), its normal the slip (maximum dissipation), its table
// exact between nodes, it lies inside the ellipse by the documented margin,
// and its return lands on it along the normal the dampers weight.
#include "limit_surface.hpp"
#include "support/patch_integrals.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace torsim::plugins {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// F̂, M̂ by the definition (tests/support/patch_integrals.hpp).
std::array<double, 2> by_definition(double kappa, double eps, int nt = 600, int nth = 1200) {
  return test::patch_integrals(kappa, eps, nt, nth);
}

TEST(PatchLimitSurface, ItsEndsAreThePureMotions) {
  for (const auto& [kappa, c] : {std::pair{0.0, 2.0 / 3.0}, std::pair{0.5, 3 * kPi / 16}}) {
    const PatchLimitSurface& S = PatchLimitSurface::of(kappa);
    EXPECT_NEAR(S.at(0).F, 0, 1e-15);
    EXPECT_NEAR(S.at(0).M, c, 1e-12) << "kappa = " << kappa;
    EXPECT_NEAR(S.at(kPi / 2).F, 1, 1e-15);
    EXPECT_NEAR(S.at(kPi / 2).M, 0, 1e-15);
  }
  EXPECT_THROW(PatchLimitSurface::of(1.0), std::invalid_argument);
}

TEST(PatchLimitSurface, ItsPointsAreThePatchIntegrals) {
  // The definition's quadrature converges at second order (the slip's
  // direction jumps at the centre of rotation): its error at 600 × 1200 is
  // estimated from 300 × 600 and the tolerance is three times that.
  for (double kappa : {0.0, 0.5})
    for (double eps : {0.05, 0.3, 0.7, 0.95, 1.0, 1.05, 1.6, 4.0}) {
      const auto fine = by_definition(kappa, eps), coarse = by_definition(kappa, eps, 300, 600);
      const auto exact = PatchLimitSurface::integrals(kappa, eps);
      for (int j = 0; j < 2; ++j) {
        const double err = std::abs(fine[j] - coarse[j]) / 3;
        EXPECT_NEAR(exact[j], fine[j], 3 * err + 1e-9)
            << (j ? "M" : "F") << " at kappa = " << kappa << ", eps = " << eps;
      }
    }
}

TEST(PatchLimitSurface, TheTableInterpolatesTheIntegralsBetweenItsNodes) {
  for (double kappa : {0.0, 0.5}) {
    const PatchLimitSurface& S = PatchLimitSurface::of(kappa);
    double worst = 0;
    for (int k = 0; k < 200; ++k) {
      const double psi = (k + 0.37) * (kPi / 2) / 200;  // off the nodes
      const auto I = PatchLimitSurface::integrals(kappa, std::tan(psi));
      const PatchLimitSurface::Point p = S.at(psi);
      worst = std::max({worst, std::abs(p.F - I[0]), std::abs(p.M - I[1])});
    }
    EXPECT_LT(worst, 2e-7) << "kappa = " << kappa;
  }
}

TEST(PatchLimitSurface, ItsNormalIsTheSlipTwist) {
  // Maximum dissipation: along the surface (F̂′, M̂′) ⊥ (sin ψ, cos ψ), from
  // the integrals by central differences, and from the table's derivatives.
  for (double kappa : {0.0, 0.5}) {
    const PatchLimitSurface& S = PatchLimitSurface::of(kappa);
    for (int k = 1; k < 40; ++k) {
      const double psi = k * (kPi / 2) / 40, h = 1e-5;
      const auto a = PatchLimitSurface::integrals(kappa, std::tan(psi + h)),
                 b = PatchLimitSurface::integrals(kappa, std::tan(psi - h));
      const double dF = (a[0] - b[0]) / (2 * h), dM = (a[1] - b[1]) / (2 * h);
      EXPECT_NEAR(dF * std::sin(psi) + dM * std::cos(psi), 0, 1e-6 * (std::abs(dF) + std::abs(dM)))
          << "kappa = " << kappa << ", psi = " << psi;
      const PatchLimitSurface::Point p = S.at(psi);
      EXPECT_NEAR(p.dF * std::sin(psi) + p.dM * std::cos(psi), 0,
                  1e-5 * (std::abs(p.dF) + std::abs(p.dM)))
          << "table, kappa = " << kappa << ", psi = " << psi;
      EXPECT_GT(p.dF, 0);
      EXPECT_LT(p.dM, 0);
    }
  }
}

TEST(PatchLimitSurface, LiesInsideTheEllipseBySixPercent) {
  // The ellipse (F̂)² + (M̂/c)² = 1 touches the exact surface at the pure
  // motions and lies outside it between them: along a ray from the origin
  // the exact surface is at most 6.58 % (uniform) and 6.00 % (Hertz) inside
  // it (docs/model.md §8.4).
  for (const auto& [kappa, gap] : {std::pair{0.0, 0.0658}, std::pair{0.5, 0.0600}}) {
    const PatchLimitSurface& S = PatchLimitSurface::of(kappa);
    double worst = 0;
    for (int k = 0; k <= 2000; ++k) {
      const PatchLimitSurface::Point p = S.at(k * (kPi / 2) / 2000);
      const double e = std::hypot(p.F, p.M / S.c());
      EXPECT_LE(e, 1 + 1e-12);
      worst = std::max(worst, 1 - e);
    }
    EXPECT_NEAR(worst, gap, 5e-4) << "kappa = " << kappa;
  }
}

TEST(PatchLimitSurface, AHomogeneousDisksSlipRatioSettlesAtFarkassValue) {
  // A disk (J = m a²/2) sliding and spinning on the surface keeps its slip
  // ratio ε = v/(aω) where v̇/v = ω̇/ω: F̂(ε) = 2 ε M̂(ε), and dε/dt has the
  // sign of 2 ε M̂ − F̂. On the uniform patch that point is ε* = 0.653
  // (Farkas, Bartels, Unger & Wolf, PRL 90, 248302, 2003) and it attracts.
  // Under Hertz's pressure there is none: F̂ − 2 ε M̂ > 0 for every ε > 0
  // (≈ ε³ near 0, F̂′(0) = 2c), so the ratio falls towards 0 — the spin
  // outlasts the slide. The ellipse with associated flow has ε = c² F̂/M̂
  // and no such point unless c² = 1/2 (docs/model.md §8.4).
  auto rate = [](double kappa, double eps) {
    const auto I = PatchLimitSurface::integrals(kappa, eps);
    return I[0] - 2 * eps * I[1];
  };
  double lo = 0.05, hi = 5;
  ASSERT_LT(rate(0, lo), 0) << "below the point the ratio rises";
  ASSERT_GT(rate(0, hi), 0) << "above it, it falls";
  for (int it = 0; it < 60; ++it) (rate(0, 0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  EXPECT_NEAR(lo, 0.653, 0.01 * 0.653);
  for (double eps = 0.02; eps < 20; eps *= 1.2) {
    EXPECT_GT(rate(0.5, eps), 0) << "Hertz, eps = " << eps;
    if (eps < 0.1) {
      EXPECT_NEAR(rate(0.5, eps) / (eps * eps * eps), rate(0.5, 0.02) / 8e-6, 0.05 * rate(0.5, 0.02) / 8e-6);
    }
  }
}

TEST(PatchLimitSurface, TheReturnLandsOnTheSurfaceAlongTheDampersNormal) {
  // For a trial (f, m) outside, the carried pair is on the surface and the
  // slip (f − F̂, β (m − M̂)) ≥ 0 lies along its normal (sin ψ, cos ψ): the
  // dampers' weighted closest point. Inside, the trial is kept.
  std::mt19937 g(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (double kappa : {0.0, 0.5}) {
    const PatchLimitSurface& S = PatchLimitSurface::of(kappa);
    int outside = 0, inside = 0;
    for (int k = 0; k < 4000; ++k) {
      const double f = 2 * u(g) * (k % 11 == 0 ? 0 : 1), m = 1.2 * u(g) * (k % 13 == 0 ? 0 : 1);
      const double beta = std::pow(10.0, -3 + 6 * u(g));
      const PatchLimitSurface::Return r = S.project(f, m, beta);
      const PatchLimitSurface::Point p = S.at(r.psi);
      if (!r.outside) {
        ++inside;
        EXPECT_EQ(r.F, f);
        EXPECT_EQ(r.M, m);
        // inside: below the surface at its own force
        if (f < 1) {
          double lo = 0, hi = kPi / 2;
          for (int it = 0; it < 60; ++it) (S.at(0.5 * (lo + hi)).F < f ? lo : hi) = 0.5 * (lo + hi);
          EXPECT_LE(m, S.at(lo).M + 1e-12);
        }
        continue;
      }
      ++outside;
      EXPECT_NEAR(r.F, p.F, 1e-12);
      EXPECT_NEAR(r.M, p.M, 1e-12);
      const double sf = f - r.F, sm = beta * (m - r.M);
      EXPECT_GE(sf, -1e-12);
      EXPECT_GE(sm, -1e-12);
      EXPECT_NEAR(sf * std::cos(r.psi) - sm * std::sin(r.psi), 0, 1e-9 * (1 + sf + sm))
          << "f = " << f << ", m = " << m << ", beta = " << beta;
    }
    EXPECT_GT(outside, 1000);
    EXPECT_GT(inside, 500);
  }
}

TEST(PatchLimitSurface, ItsSwitchingFunctionSaysOutsideAndTheHeldReturnWorksFromInside) {
  // switching() > 0 exactly where project() returns (the trial outside); a
  // slider held slipping returns an inside trial to the surface by the same
  // flow rule (the slip ≤ 0 along the normal), and an outside one as project().
  std::mt19937 g(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (double kappa : {0.0, 0.5}) {
    const PatchLimitSurface& S = PatchLimitSurface::of(kappa);
    int inside = 0;
    for (int k = 0; k < 4000; ++k) {
      const double f = 2 * u(g) * (k % 11 == 0 ? 0 : 1), m = 1.2 * u(g) * (k % 13 == 0 ? 0 : 1);
      const double beta = std::pow(10.0, -3 + 6 * u(g));
      const PatchLimitSurface::Return r = S.project(f, m, beta), h = S.project(f, m, beta, 1),
                                      kept = S.project(f, m, beta, -1);
      if (f == 0 && m == 0) continue;
      EXPECT_EQ(r.switching > 0, r.outside) << "f = " << f << ", m = " << m;
      EXPECT_EQ(h.switching, r.switching);
      EXPECT_FALSE(kept.outside);  // held sticking: the trial, wherever it lies
      EXPECT_EQ(kept.F, f);
      EXPECT_EQ(kept.M, m);
      if (r.outside) {
        EXPECT_EQ(h.F, r.F);
        EXPECT_EQ(h.M, r.M);
        continue;
      }
      ++inside;
      ASSERT_TRUE(h.outside);
      const PatchLimitSurface::Point p = S.at(h.psi);
      EXPECT_NEAR(h.F, p.F, 1e-12);
      EXPECT_NEAR(h.M, p.M, 1e-12);
      const double sf = f - h.F, sm = beta * (m - h.M);
      EXPECT_LE(sf, 1e-12);
      EXPECT_LE(sm, 1e-12);
      EXPECT_NEAR(sf * std::cos(h.psi) - sm * std::sin(h.psi), 0, 1e-9 * (1 + std::abs(sf) + std::abs(sm)))
          << "f = " << f << ", m = " << m << ", beta = " << beta;
    }
    EXPECT_GT(inside, 500);
  }
}

}  // namespace
}  // namespace torsim::plugins
