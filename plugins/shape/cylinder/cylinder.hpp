// Shape `cylinder`: a solid circular cylinder of radius R and height H, its
// axis along the body's z (vertical at the start), so the fingers touch its
// curved side (docs/model.md §2).
//   side:  n = (c_x, c_y, 0)/ρ,  p = (R n_x, R n_y, c_z),  h = ρ − R,
//          S = (I − n nᵀ − e_z e_zᵀ)/R          (ρ = √(c_x² + c_y²), |c_z| ≤ H/2)
//   caps:  n = ±e_z, S = 0 (ρ ≤ R, |c_z| > H/2); the rims between: S NaN
//   I = (m (3R² + H²)/12, m (3R² + H²)/12, m R²/2)
// Parameters
//   radius [m], height [m]  (defaults 24 and 48 mm: the cube's half-edge and edge)
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "torsim/params.hpp"
#include "torsim/shape.hpp"

namespace torsim::plugins {

class Cylinder final : public Shape {
 public:
  explicit Cylinder(const ParamSet& p) : R_(p.real("radius")), hz_(0.5 * p.real("height")) {}
  static std::vector<ParamSpec> params() {
    return {real_param("radius", "m", 0.024, 1e-6, 10, "the radius of the curved side"),
            real_param("height", "m", 0.048, 1e-6, 10, "the height, along the body's z axis")};
  }

 private:
  Nearest do_nearest(const Vec3& c) const override {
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
    return Vec3(a, a, 0.5 * m * R_ * R_);
  }
  double do_support(const Vec3& u) const override {
    return R_ * std::hypot(u.x(), u.y()) + hz_ * std::abs(u.z());
  }
  View do_view() const override { return {"cylinder", Vec3(R_, R_, hz_)}; }

  double R_, hz_;
};

}  // namespace torsim::plugins
