// Torsion plugin `region` (tests only): a classifier with a known answer for
// combine: refine. Its parameters are a point (x, y, z); inside the region it
// returns a non-finite torque, so the run's status is `failed` at t = 0;
// outside it carries no torque (a run of the paper scenario without torsion).
//   circle: x² + y² < r²          wedge: y > |x| − 0.2 (a right angle, 2-D)
//   sphere: x² + y² + z² < r²
#include <torsim/params.hpp>
#include <torsim/plugin.hpp>
#include <torsim/torsion_model.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace torsim::test_plugins {

class Region final : public TorsionModel {
 public:
  explicit Region(const ParamSet& p)
      : x_(p.real("x")), y_(p.real("y")), z_(p.real("z")), r_(p.real("radius")),
        shape_(p.choice("shape")) {}
  static std::vector<ParamSpec> params() {
    return {real_param("x", "1", 0, -10, 10, "the point's x"),
            real_param("y", "1", 0, -10, 10, "the point's y"),
            real_param("z", "1", 0, -10, 10, "the point's z"),
            real_param("radius", "1", 0.5, 0, 10, "the circle's or the sphere's radius"),
            choice_param("shape", "circle", {"circle", "wedge", "sphere"}, "the region")};
  }
  bool inside() const {
    if (shape_ == "circle") return x_ * x_ + y_ * y_ < r_ * r_;
    if (shape_ == "sphere") return x_ * x_ + y_ * y_ + z_ * z_ < r_ * r_;
    return y_ > std::abs(x_) - 0.2;  // wedge
  }

 private:
  Result do_evaluate(const ContactState&, StateIn, StateOut) const override {
    Result r;
    if (inside()) r.object_torque = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    return r;
  }
  double x_, y_, z_, r_;
  std::string shape_;
};

}  // namespace torsim::test_plugins

TORSIM_PLUGIN(torsim::test_plugins::Region, torsim::PluginKind::Torsion, "region", "1.0.0",
              "tests: a failed run inside a circle, a wedge or a sphere (combine: refine)")
