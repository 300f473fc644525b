#include "limit_surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace torsim::plugins {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kIntervals = 512;  // slip angles ψ_k = k π / 1024

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n).
struct GaussLegendre {
  std::vector<double> x, w;
  explicit GaussLegendre(int n) : x(static_cast<std::size_t>(n)), w(static_cast<std::size_t>(n)) {
    for (int i = 0; i < n; ++i) {
      double t = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 1;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1, p1 = t;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2 * k - 1) * t * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (t * p1 - p0) / (t * t - 1);
        const double step = p1 / dp;
        t -= step;
        if (std::abs(step) < 1e-16) break;
      }
      x[static_cast<std::size_t>(i)] = t;
      w[static_cast<std::size_t>(i)] = 2 / ((1 - t * t) * dp * dp);
    }
  }
};

/// ∫ ρᵏ ((ρ − ρ1)(ρ2 − ρ))^κ dρ over max(ρ1, 0) ≤ ρ ≤ ρ2, k = 1, 2: closed
/// forms (κ = 1/2 with ρ = m − h cos θ).
void radial(double kappa, double r1, double r2, double& I1, double& I2) {
  const double lo = std::max(r1, 0.0);
  if (kappa == 0) {
    I1 = (r2 * r2 - lo * lo) / 2;
    I2 = (r2 * r2 * r2 - lo * lo * lo) / 3;
    return;
  }
  const double m = (r1 + r2) / 2, h = (r2 - r1) / 2;
  double S0 = kPi / 2, S1 = 0, S2 = kPi / 8;  // ∫ sin², cos sin², cos² sin² over [θ_lo, π]
  if (r1 < 0) {
    const double c = std::clamp(m / h, -1.0, 1.0), s = std::sqrt(1 - c * c);
    const double th = std::acos(c), s2 = 2 * s * c, c2 = c * c - s * s, s4 = 2 * s2 * c2;
    S0 = kPi / 2 - th / 2 + s2 / 4;
    S1 = -s * s * s / 3;
    S2 = kPi / 8 - th / 8 + s4 / 32;
  }
  I1 = h * h * (m * S0 - h * S1);
  I2 = h * h * (m * m * S0 - 2 * m * h * S1 + h * h * S2);
}

}  // namespace

std::array<double, 2> PatchLimitSurface::integrals(double kappa, double eps) {
  if (!std::isfinite(eps)) return {1.0, 0.0};
  // Polar coordinates (ρ, φ) about the instantaneous centre (0, ε) (a = 1,
  // ω = 1): u = ρ (−sin φ, cos φ), so û depends on φ alone.
  double F = 0, M = 0;
  auto ray = [&](double sphi, double cphi, double w) {
    const double disc = 1 - eps * eps * cphi * cphi;
    if (!(disc > 0)) return;
    const double D = std::sqrt(disc), r1 = -eps * sphi - D, r2 = -eps * sphi + D;
    if (!(r2 > 0)) return;
    double I1, I2;
    radial(kappa, r1, r2, I1, I2);
    F += w * (-sphi) * I1;
    M += w * (I2 + eps * sphi * I1);
  };
  if (eps <= 1) {  // the centre in the patch: every ray, periodic trapezoid
    // (2048 angles; the rays at φ and π − φ mirror each other: half of them, twice)
    const int n = 2048;
    for (int j = -n / 4; j <= n / 4; ++j) {
      const double phi = 2 * kPi * j / n;
      ray(std::sin(phi), std::cos(phi), (std::abs(j) == n / 4 ? 1 : 2) * 2 * kPi / n);
    }
  } else {  // outside: φ = −π/2 + α, |α| ≤ α0 = asin(1/ε), α = α0 sin t
    static const GaussLegendre gl(96);
    const double a0 = std::asin(1 / eps);
    for (std::size_t j = 0; j < gl.x.size(); ++j) {
      const double t = kPi / 2 * gl.x[j], alpha = a0 * std::sin(t);
      ray(-std::cos(alpha), std::sin(alpha), gl.w[j] * kPi / 2 * a0 * std::cos(t));
    }
  }
  const double Z = kPi / (kappa + 1);  // ∫ (1 − r²)^κ dA over the unit disk
  return {F / Z, M / Z};
}

PatchLimitSurface::PatchLimitSurface(double kappa) : h_(kPi / 2 / kIntervals) {
  const int n = kIntervals;
  F_.resize(n + 1);
  M_.resize(n + 1);
  dF_.resize(n + 1);
  dM_.resize(n + 1);
  for (int k = 0; k <= n; ++k) {
    const auto [F, M] = integrals(kappa, k == n ? std::numeric_limits<double>::infinity()
                                                : std::tan(k * h_));
    F_[static_cast<std::size_t>(k)] = F;
    M_[static_cast<std::size_t>(k)] = M;
  }
  // Derivatives: fourth-order central differences, the ends by symmetry
  // (F̂ odd and M̂ even about ψ = 0; F̂ even and M̂ odd about ψ = π/2).
  auto Fx = [&](int k) {
    return k < 0 ? -F_[static_cast<std::size_t>(-k)] : k > n ? F_[static_cast<std::size_t>(2 * n - k)]
                                                              : F_[static_cast<std::size_t>(k)];
  };
  auto Mx = [&](int k) {
    return k < 0 ? M_[static_cast<std::size_t>(-k)] : k > n ? -M_[static_cast<std::size_t>(2 * n - k)]
                                                            : M_[static_cast<std::size_t>(k)];
  };
  for (int k = 0; k <= n; ++k) {
    dF_[static_cast<std::size_t>(k)] = (-Fx(k + 2) + 8 * Fx(k + 1) - 8 * Fx(k - 1) + Fx(k - 2)) / (12 * h_);
    dM_[static_cast<std::size_t>(k)] = (-Mx(k + 2) + 8 * Mx(k + 1) - 8 * Mx(k - 1) + Mx(k - 2)) / (12 * h_);
  }
}

const PatchLimitSurface& PatchLimitSurface::of(double kappa) {
  if (kappa == 0) {
    static const PatchLimitSurface uniform(0);
    return uniform;
  }
  if (kappa == 0.5) {
    static const PatchLimitSurface hertz(0.5);
    return hertz;
  }
  throw std::invalid_argument("the exact limit surface is tabulated for a uniform (exponent 0) or "
                              "Hertzian (exponent 1/2) pressure, not exponent " +
                              std::to_string(kappa));
}

PatchLimitSurface::Point PatchLimitSurface::at(double psi) const {
  const double x = std::clamp(psi, 0.0, kPi / 2) / h_;
  const int k = std::min(static_cast<int>(x), kIntervals - 1);
  const double t = x - k, t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2,
               h11 = t3 - t2;
  const double d00 = (6 * t2 - 6 * t) / h_, d10 = 3 * t2 - 4 * t + 1, d01 = -d00, d11 = 3 * t2 - 2 * t;
  const auto i = static_cast<std::size_t>(k);
  Point p;
  p.F = h00 * F_[i] + h10 * h_ * dF_[i] + h01 * F_[i + 1] + h11 * h_ * dF_[i + 1];
  p.M = h00 * M_[i] + h10 * h_ * dM_[i] + h01 * M_[i + 1] + h11 * h_ * dM_[i + 1];
  p.dF = d00 * F_[i] + d10 * dF_[i] + d01 * F_[i + 1] + d11 * dF_[i + 1];
  p.dM = d00 * M_[i] + d10 * dM_[i] + d01 * M_[i + 1] + d11 * dM_[i + 1];
  return p;
}

namespace {

/// A root of g on [lo, hi] where g(lo) ≥ 0 ≥ g(hi): Newton's steps kept in
/// the bracket, bisection where one would leave it.
template <class G>
double bracketed_root(G g, double lo, double hi) {
  double x = 0.5 * (lo + hi);
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    double v, dv;
    g(x, v, dv);
    if (v == 0) return x;
    (v > 0 ? lo : hi) = x;
    double next = x - v / dv;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) < 1e-15) return next;
    x = next;
  }
  return x;
}

}  // namespace

double PatchLimitSurface::psi_F(double f) const {
  return f >= 1 ? kPi / 2 : bracketed_root([&](double x, double& v, double& dv) {
    const Point p = at(x);
    v = f - p.F;
    dv = -p.dF;
  }, 0.0, kPi / 2);
}

double PatchLimitSurface::psi_M(double m) const {
  return m >= c() ? 0.0 : bracketed_root([&](double x, double& v, double& dv) {
    const Point p = at(x);
    v = p.M - m;
    dv = p.dM;
  }, 0.0, kPi / 2);
}

PatchLimitSurface::Return PatchLimitSurface::returned(double f, double m, double beta, double a,
                                                      double b) const {
  // The slip (f − F̂, β (m − M̂)) along the surface's normal (sin ψ, cos ψ):
  // one root between a and b, where both differences have one sign.
  Return r;
  r.psi = bracketed_root([&](double x, double& v, double& dv) {
    const Point p = at(x);
    const double s = std::sin(x), c = std::cos(x);
    v = (f - p.F) * c - beta * (m - p.M) * s;
    dv = -p.dF * c - (f - p.F) * s + beta * p.dM * s - beta * (m - p.M) * c;
  }, a, b);
  const Point p = at(r.psi);
  r.outside = true;
  r.F = p.F;
  r.M = p.M;
  return r;
}

PatchLimitSurface::Return PatchLimitSurface::project(double f, double m, double beta,
                                                     int held) const {
  Return r;
  r.F = f;
  r.M = m;
  // The trial is outside iff m exceeds the surface at ψ_F (F̂ rises and M̂
  // falls with ψ).
  const double psiF = psi_F(f);
  r.switching = f < 1 ? m - at(psiF).M : m + f - 1;
  if (!(f > 0) && !(m > 0)) return r;
  const bool outside = r.switching > 0;
  if (held < 0 || (!outside && held == 0)) return r;
  const double sw = r.switching, psiM = psi_M(m);
  if (outside) {  // the root in [ψ_M, ψ_F], both differences ≥ 0
    r = returned(f, m, beta, std::min(psiM, psiF), psiF);
    r.F = std::min(r.F, f);
    r.M = std::min(r.M, m);
  } else {  // inside, held slipping: ψ_F < ψ_M, both differences ≤ 0 between
    r = returned(f, m, beta, psiF, std::max(psiF, psiM));
  }
  r.switching = sw;
  return r;
}

}  // namespace torsim::plugins
