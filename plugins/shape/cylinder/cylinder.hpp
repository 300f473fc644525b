// Shape `cylinder`: a solid circular cylinder of radius R and height H, its
// axis along the body's z (the default: vertical at the start, the fingers
// on its curved side), y (lying across the fingers: on its curved side, the
// contact free to roll around the axis) or x (pointing at the fingers: they
// press its flat caps) (docs/model.md §2). In the cylinder's own coordinates
// (w along the axis; the body's coordinates with the axis and z swapped):
//   side:  n = (c_u, c_v, 0)/ρ,  p = (R n_u, R n_v, c_w),  h = ρ − R,
//          S = (I − n nᵀ − e_w e_wᵀ)/R          (ρ = √(c_u² + c_v²), |c_w| ≤ H/2)
//   caps:  n = ±e_w, S = 0 (ρ ≤ R, |c_w| > H/2); the rims between: S NaN
//   I = (m (3R² + H²)/12, m (3R² + H²)/12, m R²/2)
// Parameters
//   radius [m], height [m]  (defaults 24 and 48 mm: the cube's half-edge and edge)
//   axis    z, y or x       (default z)
#pragma once

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "torsim/params.hpp"
#include "torsim/shape.hpp"

namespace torsim::plugins {

class Cylinder final : public Shape {
 public:
  explicit Cylinder(const ParamSet& p)
      : R_(p.real("radius")),
        hz_(0.5 * p.real("height")),
        axis_(axis_index(p.choice("axis"))) {}
  static std::vector<ParamSpec> params() {
    return {real_param("radius", "m", 0.024, 1e-6, 10, "the radius of the curved side"),
            real_param("height", "m", 0.048, 1e-6, 10, "the height, along the axis"),
            choice_param("axis", "z", {"z", "y", "x"},
                         "the body axis the cylinder's axis lies along: z (upright, the "
                         "fingers on its side), y (lying across the fingers, on its side) or "
                         "x (the fingers on its flat caps)")};
  }

 private:
  /// The body's coordinates ↔ the cylinder's own (the axis as the third): a swap.
  Vec3 own(Vec3 v) const {
    std::swap(v(axis_), v(2));
    return v;
  }
  Nearest do_nearest(const Vec3& body_c) const override {
    Nearest r = nearest_own(own(body_c));
    r.point = own(r.point);
    r.normal = own(r.normal);
    if (axis_ != 2) {  // S in the body's axes: the swap on its rows and columns
      r.curvature.row(axis_).swap(r.curvature.row(2));
      r.curvature.col(axis_).swap(r.curvature.col(2));
    }
    return r;
  }
  Nearest nearest_own(const Vec3& c) const {
    Nearest r;
    const double rho = std::hypot(c.x(), c.y());
    const Vec3 radial = rho > 0 ? Vec3(c.x() / rho, c.y() / rho, 0) : Vec3::UnitX();
    const double side = rho - R_, cap = std::abs(c.z()) - hz_;  // signed distances
    const Vec3 ez = Vec3::UnitZ();
    if (cap <= 0 && side >= cap) {  // the side: outside beside it, or inside nearer it
      r.normal = radial;
      r.point = Vec3(R_ * radial.x(), R_ * radial.y(), c.z());
      r.distance = side;
      r.curvature = (Mat3::Identity() - radial * radial.transpose() - ez * ez.transpose()) / R_;
      return r;
    }
    if (side <= 0) {  // a cap
      r.normal = Vec3(0, 0, c.z() < 0 ? -1.0 : 1.0);
      r.point = Vec3(c.x(), c.y(), std::copysign(hz_, c.z()));
      r.distance = cap;
      r.curvature.setZero();
      return r;
    }
    r.point = Vec3(R_ * radial.x(), R_ * radial.y(), std::copysign(hz_, c.z()));  // a rim
    r.distance = (c - r.point).norm();
    r.normal = (c - r.point) / r.distance;
    r.curvature.setConstant(std::numeric_limits<double>::quiet_NaN());
    return r;
  }
  Vec3 do_inertia(double m) const override {
    const double H = 2 * hz_, a = m * (3 * R_ * R_ + H * H) / 12;
    return own(Vec3(a, a, 0.5 * m * R_ * R_));
  }
  double do_support(const Vec3& body_u) const override {
    const Vec3 u = own(body_u);
    return R_ * std::hypot(u.x(), u.y()) + hz_ * std::abs(u.z());
  }
  View do_view() const override {
    static const char* const kPrimitive[3] = {"cylinder-x", "cylinder-y", "cylinder"};
    return {kPrimitive[axis_], own(Vec3(R_, R_, hz_))};
  }

  double R_, hz_;
  int axis_;  ///< the body axis of the cylinder's axis: 0 x, 1 y, 2 z
  static int axis_index(const std::string& a) { return a == "x" ? 0 : a == "y" ? 1 : 2; }
};

}  // namespace torsim::plugins
