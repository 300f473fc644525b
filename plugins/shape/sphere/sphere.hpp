// Shape `sphere`: a solid ball of radius R (docs/model.md §2).
//   p = R c/|c|,  n = c/|c|,  h = |c| − R,  S = (I − n nᵀ)/R
//   I = 2/5 m R² about every axis
// Parameters
//   radius [m]  R (default 24 mm: the cube's half-edge, so the paper's
//               placement is unchanged)
#pragma once

#include <vector>

#include "torsim/params.hpp"
#include "torsim/shape.hpp"

namespace torsim::plugins {

class Sphere final : public Shape {
 public:
  explicit Sphere(const ParamSet& p) : R_(p.real("radius")) {}
  static std::vector<ParamSpec> params() {
    return {real_param("radius", "m", 0.024, 1e-6, 10, "the ball's radius")};
  }

 private:
  Nearest do_nearest(const Vec3& c) const override {
    Nearest r;
    const double d = c.norm();
    r.normal = d > 0 ? Vec3(c / d) : Vec3::UnitX();
    r.point = R_ * r.normal;
    r.distance = d - R_;
    r.curvature = (Mat3::Identity() - r.normal * r.normal.transpose()) / R_;
    return r;
  }
  Vec3 do_inertia(double m) const override { return Vec3::Constant(0.4 * m * R_ * R_); }
  double do_support(const Vec3& u) const override { return R_ * u.norm(); }
  View do_view() const override { return {"ellipsoid", Vec3::Constant(R_)}; }

  double R_;
};

}  // namespace torsim::plugins
