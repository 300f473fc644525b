// Shape `ellipsoid`: a solid ellipsoid of semi-axes a, b, c along the body's
// axes (docs/model.md §2). For a point q, the nearest surface point is
//   p_k = a_k² q_k/(a_k² + t)  with t the root of Σ (a_k q_k/(a_k² + t))² = 1
// (t > 0 outside, in (−min a_k², 0) inside), found by Newton's method
// safeguarded by bisection; then with g = (p_k/a_k²),
//   n = g/|g|,  h = t |g|,  S = P diag(1/a_k²) P / |g|,  P = I − n nᵀ
//   I = m/5 (b² + c², a² + c², a² + b²)
// Parameters
//   a, b, c [m]  the semi-axes along x, y, z (defaults 24, 18, 30 mm)
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "torsim/params.hpp"
#include "torsim/shape.hpp"

namespace torsim::plugins {

class Ellipsoid final : public Shape {
 public:
  explicit Ellipsoid(const ParamSet& p)
      : a_(p.real("a"), p.real("b"), p.real("c")), a2_(a_.cwiseProduct(a_)) {}
  static std::vector<ParamSpec> params() {
    return {real_param("a", "m", 0.024, 1e-6, 10, "the semi-axis along x (the fingers touch its ends)"),
            real_param("b", "m", 0.018, 1e-6, 10, "the semi-axis along y"),
            real_param("c", "m", 0.030, 1e-6, 10, "the semi-axis along z")};
  }

 private:
  double residual(const Vec3& q, double t, double* slope) const {
    double f = -1, df = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = a2_(k) + t, u = a_(k) * q(k) / d;
      f += u * u;
      df -= 2 * u * u / d;
    }
    *slope = df;
    return f;
  }
  Nearest do_nearest(const Vec3& q) const override {
    // f(t) = Σ (a_k q_k/(a_k² + t))² − 1 decreases on t > −min a_k²: bracket its root.
    double slope = 0;
    const double f0 = residual(q, 0, &slope);
    double lo, hi;
    if (f0 >= 0) {
      lo = 0;
      hi = a_.maxCoeff() * q.norm();
    } else {
      lo = -a2_.minCoeff();
      hi = 0;
    }
    double t = f0 >= 0 ? 0.0 : 0.5 * lo;
    for (int it = 0; it < 200 && hi - lo > 1e-16 * (std::abs(lo) + std::abs(hi)); ++it) {
      const double f = residual(q, t, &slope);
      if (f == 0) break;
      (f > 0 ? lo : hi) = t;
      double next = slope < 0 ? t - f / slope : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (next == t) break;
      t = next;
    }
    Nearest r;
    Vec3 g;
    for (int k = 0; k < 3; ++k) {
      r.point(k) = a2_(k) * q(k) / (a2_(k) + t);
      g(k) = r.point(k) / a2_(k);
    }
    const double gn = g.norm();
    r.normal = g / gn;
    r.distance = t * gn;
    const Mat3 P = Mat3::Identity() - r.normal * r.normal.transpose();
    r.curvature = P * a2_.cwiseInverse().asDiagonal() * P / gn;
    return r;
  }
  Vec3 do_inertia(double m) const override {
    return m / 5 * Vec3(a2_(1) + a2_(2), a2_(0) + a2_(2), a2_(0) + a2_(1));
  }
  double do_support(const Vec3& u) const override { return a_.cwiseProduct(u).norm(); }
  View do_view() const override { return {"ellipsoid", a_}; }

  Vec3 a_, a2_;
};

}  // namespace torsim::plugins
