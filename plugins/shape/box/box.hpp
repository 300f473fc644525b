// Shape `box`: a rectangular block of edges x, y, z along the body's axes
// (the default, a cube of the paper's 48 mm edge; docs/model.md §2).
//
// The fingers touch the faces x = ±x/2: the engine uses the paper's
// flat-face geometry there (flat_faces()), Eqs. (2), (7). nearest() is the
// exact nearest point of the box: on a face S = 0; on an edge or a corner,
// where the normal turns abruptly, S is NaN.
//   I = m/12 (y² + z², x² + z², x² + y²)          (a cube: m x²/6)
// Parameters
//   x, y, z [m]  the edges (object.size: a cube, all three the same)
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "torsim/params.hpp"
#include "torsim/shape.hpp"

namespace torsim::plugins {

class Box final : public Shape {
 public:
  explicit Box(const ParamSet& p) : edge_(p.real("x"), p.real("y"), p.real("z")), half_(0.5 * edge_) {}
  static std::vector<ParamSpec> params() {
    return {real_param("x", "m", 0.048, 1e-6, 10, "the edge along the body's x axis (the fingers touch its x faces)"),
            real_param("y", "m", 0.048, 1e-6, 10, "the edge along y"),
            real_param("z", "m", 0.048, 1e-6, 10, "the edge along z (vertical at the start)")};
  }

 private:
  Nearest do_nearest(const Vec3& c) const override {
    Nearest r;
    const Vec3 q = c.cwiseMax(-half_).cwiseMin(half_);
    int outside = 0, axis = 0;
    for (int k = 0; k < 3; ++k)
      if (q(k) != c(k)) ++outside, axis = k;
    if (outside == 0) {  // inside: the nearest face, at a negative distance
      (half_ - c.cwiseAbs()).minCoeff(&axis);
      r.point = c;
      r.point(axis) = std::copysign(half_(axis), c(axis));
    } else {
      r.point = q;
    }
    if (outside <= 1) {
      r.normal = Vec3::Zero();
      r.normal(axis) = c(axis) < 0 ? -1.0 : 1.0;
      r.curvature.setZero();
      r.distance = std::abs(c(axis)) - half_(axis);
      return r;
    }
    r.distance = (c - q).norm();  // an edge or a corner
    r.normal = (c - q) / r.distance;
    r.curvature.setConstant(std::numeric_limits<double>::quiet_NaN());
    return r;
  }
  Vec3 do_inertia(double m) const override {
    const double x = edge_(0), y = edge_(1), z = edge_(2);
    // Written so that a cube's is bit for bit m x x / 6.
    return Vec3((m * y * y + m * z * z) / 12, (m * x * x + m * z * z) / 12,
                (m * x * x + m * y * y) / 12);
  }
  double do_support(const Vec3& u) const override { return half_.dot(u.cwiseAbs()); }
  View do_view() const override { return {"box", half_}; }
  bool do_flat_faces() const override { return true; }

  Vec3 edge_, half_;
};

}  // namespace torsim::plugins
