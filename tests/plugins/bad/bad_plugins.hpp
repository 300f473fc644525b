// Deliberately broken plugins for the loader's tests (built with
// torsim_add_plugin into tests' own folder, never installed).
#pragma once

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "torsim/params.hpp"
#include "torsim/shape.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim::test_plugins {

/// A torsion model with no torque at all; what matters is how it is built.
class Quiet : public TorsionModel {
 public:
  explicit Quiet(const ParamSet&) {}
  static std::vector<ParamSpec> params() { return {}; }

 private:
  Result do_evaluate(const ContactState&, StateIn, StateOut) const override { return {}; }
};

/// Its constructor throws.
class ThrowingFactory final : public TorsionModel {
 public:
  explicit ThrowingFactory(const ParamSet&) {
    throw std::runtime_error("no licence for this model");
  }
  static std::vector<ParamSpec> params() { return {}; }

 private:
  Result do_evaluate(const ContactState&, StateIn, StateOut) const override { return {}; }
};

/// It throws once the fingertip spins faster than 1e-3 rad/s.
class ThrowingEvaluate final : public TorsionModel {
 public:
  explicit ThrowingEvaluate(const ParamSet&) {}
  static std::vector<ParamSpec> params() { return {}; }

 private:
  Result do_evaluate(const ContactState& c, StateIn, StateOut) const override {
    if (c.omega_tip.norm() > 1e-3) throw std::domain_error("spin out of the model's range");
    return {};
  }
};

/// The throwing shapes' failure: a point more than 1 mm off the object's x axis.
inline void throw_off_the_x_axis(const Vec3& c) {
  if (std::hypot(c.y(), c.z()) > 1e-3) throw std::domain_error("the point is off the patch I model");
}

/// A ball of radius 24 mm that throws once the fingertip centre leaves the
/// object's x axis by 1 mm (a shape defined on part of its surface only).
class ThrowingShape final : public Shape {
 public:
  explicit ThrowingShape(const ParamSet&) {}
  static std::vector<ParamSpec> params() { return {}; }

 private:
  Nearest do_nearest(const Vec3& c) const override {
    throw_off_the_x_axis(c);
    Nearest r;
    r.normal = c.normalized();
    r.point = 0.024 * r.normal;
    r.distance = c.norm() - 0.024;
    r.curvature = (Mat3::Identity() - r.normal * r.normal.transpose()) / 0.024;
    return r;
  }
  Vec3 do_inertia(double m) const override { return Vec3::Constant(0.4 * m * 0.024 * 0.024); }
  double do_support(const Vec3& u) const override { return 0.024 * u.norm(); }
  View do_view() const override { return {"ellipsoid", Vec3::Constant(0.024)}; }
};

/// The paper's cube on the flat faces' path (its nearest point is asked only
/// after each step, for the faces' edges), throwing there once the fingertip
/// centre is 1 mm off the x axis.
class ThrowingBox final : public Shape {
 public:
  explicit ThrowingBox(const ParamSet&) {}
  static std::vector<ParamSpec> params() { return {}; }

 private:
  Nearest do_nearest(const Vec3& c) const override {
    throw_off_the_x_axis(c);
    Nearest r;
    r.normal = Vec3(c.x() < 0 ? -1.0 : 1.0, 0, 0);
    r.point = Vec3(std::copysign(0.024, c.x()), c.y(), c.z());
    r.distance = std::abs(c.x()) - 0.024;
    return r;
  }
  Vec3 do_inertia(double m) const override { return Vec3::Constant(m * 0.048 * 0.048 / 6); }
  double do_support(const Vec3& u) const override { return 0.024 * u.cwiseAbs().sum(); }
  View do_view() const override { return {"box", Vec3::Constant(0.024)}; }
  bool do_flat_faces() const override { return true; }
};

/// It dereferences a null pointer once the fingertip spins (a plugin bug).
class SegfaultEvaluate final : public TorsionModel {
 public:
  explicit SegfaultEvaluate(const ParamSet&) {}
  static std::vector<ParamSpec> params() { return {}; }

 private:
  Result do_evaluate(const ContactState& c, StateIn, StateOut) const override {
    if (c.omega_tip.norm() > 1e-3) {
      volatile double* nowhere = nullptr;
      Result r;
      r.energy = *nowhere;  // SIGSEGV
      return r;
    }
    return {};
  }
};

}  // namespace torsim::test_plugins

namespace torsim::test_plugins {

/// No torque until the fingertip spins; then, as `fault` says: none (no
/// torque, a well-behaved run), segfault (a null load), hang (a loop that
/// never returns), allocate (memory without bound, until it fails), nan (a
/// NaN object torque: a model evaluated outside its domain), stack_overflow,
/// exit (std::exit(0)), exit_now (std::_Exit(0)); allocate_at_setup asks for
/// 1 TiB when the model is built (std::bad_alloc there).
class Faulty final : public TorsionModel {
 public:
  explicit Faulty(const ParamSet& p) : fault_(p.choice("fault")) {
    if (fault_ == "allocate_at_setup") setup_.reset(new char[std::size_t(1) << 40]);  // 1 TiB
  }
  static std::vector<ParamSpec> params() {
    return {choice_param("fault", "none", {"none", "segfault", "hang", "allocate", "nan", "stack_overflow", "exit", "exit_now", "allocate_at_setup"},
                         "what goes wrong once the fingertip spins")};
  }

 private:
  Result do_evaluate(const ContactState& c, StateIn, StateOut) const override {
    if (c.omega_tip.norm() <= 1e-3 || fault_ == "none") return {};
    if (fault_ == "segfault") {
      volatile double* nowhere = nullptr;
      Result r;
      r.energy = *nowhere;  // SIGSEGV
      return r;
    }
    if (fault_ == "nan") {
      Result r;
      r.object_torque = Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0);
      return r;
    }
    if (fault_ == "stack_overflow") {
      Result r;
      r.energy = deeper(0);
      return r;
    }
    if (fault_ == "exit") std::exit(0);      // the process ends, its atexit handlers run
    if (fault_ == "exit_now") std::_Exit(0);  // the process ends, nothing runs
    if (fault_ == "hang") {
      static volatile bool forever = true;
      while (forever) {
      }
    }
    std::vector<std::unique_ptr<char[]>> hog;  // allocate
    for (;;) {
      hog.emplace_back(new char[64 << 20]);
      std::memset(hog.back().get(), 1, 4096);
    }
  }
  /// Recursion without end, each frame 4 KiB the compiler cannot drop: the
  /// stack overflows (SIGSEGV on the guard page).
  [[gnu::noinline]] static double deeper(long n) {
    static volatile bool bottom = false;  // never set: only for the compiler
    if (bottom) return 0;
    volatile char frame[4096];
    frame[n % 4096] = static_cast<char>(n);
    return deeper(n + 1) + frame[(n * 7) % 4096];
  }
  std::string fault_;
  std::unique_ptr<char[]> setup_;
};

}  // namespace torsim::test_plugins
