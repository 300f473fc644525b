// The test kit's checks of an object shape (torsim/shape.hpp).
//
//   ::testing::AssertionResult r = torsim::testing::check_shape(shape);
//
// Points: KitOptions::random_states points c outside the body, at a random
// distance (0.05 to 1 times its x extent L) along random directions, and
// twice as many inside its support box for the inertia. Checks (by name):
//   on_the_normal        c = p + h n, |n| = 1
//   distance_gradient    ∂h/∂c = n (central differences)
//   montana_kinematics   (I + h S) ∂p/∂c δ = (I − n nᵀ) δ for random δ
//   curvature            ∂n/∂c δ = S ∂p/∂c δ; S symmetric with S n = 0
//   inertia              the principal moments against a Monte Carlo integral
//                        of the body (inside: h < 0) for unit mass, to 2 %
//   support              every surface point p has pᵀu ≤ support(u)
//   smooth               at least a tenth of the points are off edges (S finite)
// Points on an edge (S NaN, as the interface asks there) are counted and
// left out of the derivative checks.
#pragma once

#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "torsim/shape.hpp"
#include "torsim/testing/kit.hpp"

namespace torsim::testing {

inline ::testing::AssertionResult check_shape(const Shape& shape, const KitOptions& o = {}) {
  Report rep("shape", o);
  std::mt19937_64 gen(o.seed);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> unit(0, 1);
  const double L = shape.support(Vec3::UnitX());
  auto direction = [&] {
    Vec3 u(normal(gen), normal(gen), normal(gen));
    return Vec3(u / u.norm());
  };
  auto text = [](const Vec3& v) {
    std::ostringstream m;
    m.precision(9);
    m << "(" << v(0) << ", " << v(1) << ", " << v(2) << ")";
    return m.str();
  };
  int smooth = 0;
  const int n = o.random_states;
  for (int i = 0; i < n; ++i) {
    const Vec3 u = direction();
    const Vec3 c = (shape.support(u) + L * (0.05 + 0.95 * unit(gen))) * u;
    const auto where = [&] { return "c = " + text(c) + " m"; };
    const Shape::Nearest s = shape.nearest(c);
    if (rep.wants("on_the_normal")) {
      rep.near("on_the_normal", "|p + h n - c|", 0, (s.point + s.distance * s.normal - c).norm(),
               1e-9 * L, where);
      rep.near("on_the_normal", "|n|", 1, s.normal.norm(), 1e-12, where);
    }
    if (rep.wants("support"))
      for (int k = 0; k < 3; ++k) {
        const Vec3 v = direction();
        rep.at_least("support", "support(u) - p.u", 0, shape.support(v) - s.point.dot(v), 1e-12 * L,
                     where);
      }
    if (!s.curvature.allFinite()) continue;  // an edge
    ++smooth;
    const double e = 1e-6 * L;
    if (rep.wants("distance_gradient"))
      for (int k = 0; k < 3; ++k) {
        const Vec3 dk = Vec3::Unit(k) * e;
        const double g = (shape.nearest(c + dk).distance - shape.nearest(c - dk).distance) / (2 * e);
        rep.near("distance_gradient", "dh/dc[" + std::to_string(k) + "]", s.normal(k), g, 1e-6,
                 where);
      }
    const Vec3 delta = direction();
    const Shape::Nearest a = shape.nearest(c + e * delta), b = shape.nearest(c - e * delta);
    if (!a.curvature.allFinite() || !b.curvature.allFinite()) continue;  // next to an edge
    const Vec3 dp = (a.point - b.point) / (2 * e), dn = (a.normal - b.normal) / (2 * e);
    const Mat3 P = Mat3::Identity() - s.normal * s.normal.transpose();
    if (rep.wants("montana_kinematics")) {
      const Vec3 lhs = (Mat3::Identity() + s.distance * s.curvature) * dp, rhs = P * delta;
      for (int k = 0; k < 3; ++k)
        rep.near("montana_kinematics", "((I + h S) dp/dc d)[" + std::to_string(k) + "]", rhs(k),
                 lhs(k), 1e-5, where);
    }
    if (rep.wants("curvature")) {
      const Vec3 Sdp = s.curvature * dp;
      for (int k = 0; k < 3; ++k)
        rep.near("curvature", "(dn/dc d)[" + std::to_string(k) + "]", Sdp(k), dn(k), 1e-5 / L,
                 where);
      rep.near("curvature", "|S - S^T|", 0, (s.curvature - s.curvature.transpose()).norm(),
               1e-9 / L, where);
      rep.near("curvature", "|S n|", 0, (s.curvature * s.normal).norm(), 1e-9 / L, where);
    }
  }
  if (rep.wants("smooth"))
    rep.at_least("smooth", "points off the edges", 0.1 * n, smooth, 0, [] { return std::string(); });
  if (rep.wants("inertia")) {
    // Unit mass: I_x = E[y² + z²] over the body, sampled in its support box.
    const Vec3 box(shape.support(Vec3::UnitX()), shape.support(Vec3::UnitY()),
                   shape.support(Vec3::UnitZ()));
    Vec3 sum = Vec3::Zero();
    int inside = 0;
    const int samples = 400 * n;
    for (int i = 0; i < samples; ++i) {
      const Vec3 q(box(0) * (2 * unit(gen) - 1), box(1) * (2 * unit(gen) - 1),
                   box(2) * (2 * unit(gen) - 1));
      if (!(shape.nearest(q).distance < 0)) continue;
      ++inside;
      sum += Vec3(q(1) * q(1) + q(2) * q(2), q(0) * q(0) + q(2) * q(2), q(0) * q(0) + q(1) * q(1));
    }
    const Vec3 I = shape.inertia(1.0);
    for (int k = 0; k < 3; ++k)
      rep.near("inertia", "I[" + std::to_string(k) + "] for m = 1 kg", sum(k) / std::max(inside, 1),
               I(k), 0.02 * I(k), [&] { return std::to_string(inside) + " points inside"; });
  }
  return rep.result();
}

}  // namespace torsim::testing
