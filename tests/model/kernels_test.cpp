// The right-hand side's kernels as the right-hand side runs them (in the AVX
// clone where this CPU has it, torsim/detail/avx_clones.hpp): both fingers'
// kinematics and both contacts' geometry give, bit for bit, what the single
// finger's entry points give (finger_kinematics, contact_geometry: the same
// code, compiled for the baseline x86-64 only), for each finger in turn, on
// inputs of every size and sign. Not a tolerance: the run's results are the
// same on a CPU without AVX only if every entry is. (A NaN's sign and payload
// are not specified by C++ and may differ; only "NaN" is compared for those.)
// What the kernels compute is tested against finite differences in
// kinematics_test.cpp and contact_geometry_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <vector>

#include "torsim/contact_geometry.hpp"
#include "torsim/kinematics.hpp"

namespace torsim {
namespace {

// ---- Comparison, entry by entry: the first that differs, with both values' bits.

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}

std::string bits(double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof v);
  std::ostringstream m;
  m << std::hexfloat << v << " (0x" << std::hex << u << ")";
  return m.str();
}

/// "" if every entry of the n doubles at a and b has the same bits, else
/// which entry differs and how.
std::string first_difference(const char* what, const double* a, const double* b, int n) {
  for (int k = 0; k < n; ++k)
    if (!same_bits(a[k], b[k]))
      return std::string(what) + "[" + std::to_string(k) + "]: expected " + bits(a[k]) +
             ", actual " + bits(b[k]);
  return "";
}

template <class M>
std::string differs(const char* what, const M& expected, const M& actual) {
  return first_difference(what, expected.data(), actual.data(), static_cast<int>(expected.size()));
}

std::string differs(const FingerKinematics& e, const FingerKinematics& a) {
  for (const std::string& d :
       {differs("tip", e.tip, a.tip), differs("tip_velocity", e.tip_velocity, a.tip_velocity),
        differs("tip_bias", e.tip_bias, a.tip_bias), differs("omega", e.omega, a.omega),
        differs("omega_bias", e.omega_bias, a.omega_bias), differs("J0", e.J0, a.J0),
        differs("Jw", e.Jw, a.Jw), differs("H", e.H, a.H),
        differs("coriolis", e.coriolis, a.coriolis)})
    if (!d.empty()) return d;
  return "";
}

std::string differs(const ContactGeometry& e, const ContactGeometry& a) {
  const double es[] = {e.side, e.penetration, e.penetration_rate, e.rho,
                       e.Y,    e.Z,           e.bias_y,           e.bias_z};
  const double as[] = {a.side, a.penetration, a.penetration_rate, a.rho,
                       a.Y,    a.Z,           a.bias_y,           a.bias_z};
  for (const std::string& d :
       {first_difference("(side, penetration, penetration_rate, rho, Y, Z, bias_y, bias_z)", es, as,
                         8),
        differs("point", e.point, a.point), differs("row_y", e.row_y, a.row_y),
        differs("row_z", e.row_z, a.row_z),
        differs("grad_penetration", e.grad_penetration, a.grad_penetration)})
    if (!d.empty()) return d;
  return "";
}

// ---- Inputs: configurations and velocities of every size and sign, exact
// zeros (the structure the hand's matrices have), signed zeros, and, for the
// kinematics, infinities and NaNs.

struct Inputs {
  std::array<Vec3, 2> base, q, qd;
  Mat3 R;
  Vec3 x, xd, w;
};

Inputs draw(std::mt19937_64& gen, int i) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> e(-8, 8);
  auto value = [&] { return n(gen) * std::pow(10.0, e(gen)); };  // 1e-8 … 1e8
  auto v3 = [&] { return Vec3(value(), value(), value()); };
  Inputs in;
  for (int f = 0; f < 2; ++f) {
    in.base[f] = Vec3(value(), value(), i % 3 == 0 ? -0.0 : 0.0);
    in.q[f] = Vec3(n(gen) * 4, n(gen) * 4, n(gen) * 4);
    in.qd[f] = v3();
    if (i % 5 == 0) in.qd[f](i % 3) = i % 2 ? 0.0 : -0.0;
  }
  in.R = Eigen::Quaterniond(n(gen), n(gen), n(gen), n(gen)).normalized().toRotationMatrix();
  if (i % 7 == 0) in.R = Mat3::Identity();  // exact zeros in the rotation too
  in.x = v3();
  in.xd = v3();
  in.w = v3();
  return in;
}

constexpr int kDraws = 20000;

using KinematicsBoth = void (*)(const HandParams&, const FingerInertia&, const std::array<Vec3, 2>&,
                                const std::array<Vec3, 2>&, const std::array<Vec3, 2>&,
                                std::array<FingerKinematics, 2>&);
using GeometryBoth = void (*)(const HandParams&, const Shape*, const Mat3&, const Vec3&, const Vec3&, const Vec3&,
                              const std::array<FingerKinematics, 2>&,
                              std::array<ContactGeometry, 2>&);

void expect_kinematics_as_single(KinematicsBoth both) {
  std::mt19937_64 gen(11);
  const HandParams p;
  const FingerInertia in = FingerInertia::from(p);
  const double special[] = {INFINITY, -INFINITY, NAN, 1e300, -5e-324};
  for (int i = 0; i < kDraws; ++i) {
    Inputs s = draw(gen, i);
    if (i % 9 == 0) s.q[i % 2](i % 3) = special[(i / 9) % 5];
    if (i % 13 == 0) s.qd[i % 2](i % 3) = special[(i / 13) % 5];
    std::array<FingerKinematics, 2> single, both_out;
    for (int f = 0; f < 2; ++f) finger_kinematics(p, in, s.base[f], s.q[f], s.qd[f], single[f]);
    both(p, in, s.base, s.q, s.qd, both_out);
    for (int f = 0; f < 2; ++f)
      ASSERT_EQ(differs(single[f], both_out[f]), "")
          << "finger_kinematics_both, draw " << i << ", finger " << f + 1;
  }
}

void expect_geometry_as_single(GeometryBoth both) {
  std::mt19937_64 gen(12);
  HandParams p;
  const FingerInertia in = FingerInertia::from(p);
  for (int i = 0; i < kDraws; ++i) {
    const Inputs s = draw(gen, i);
    std::array<FingerKinematics, 2> fk;
    for (int f = 0; f < 2; ++f) finger_kinematics(p, in, s.base[f], s.q[f], s.qd[f], fk[f]);
    if (i % 2) {  // not only the hand's structure: any J0, Jw and rates
      std::normal_distribution<double> n(0, 1);
      for (FingerKinematics& k : fk)
        for (double* m : {k.J0.data(), k.Jw.data()})
          for (int e = 0; e < 9; ++e) m[e] = (e + i) % 4 == 0 ? 0.0 : n(gen);
    }
    std::array<ContactGeometry, 2> single, both_out;
    for (int f = 0; f < 2; ++f) contact_geometry(f, p, s.R, s.x, s.xd, s.w, fk[f], single[f]);
    both(p, nullptr, s.R, s.x, s.xd, s.w, fk, both_out);
    for (int f = 0; f < 2; ++f)
      ASSERT_EQ(differs(single[f], both_out[f]), "")
          << "contact_geometry_both, draw " << i << ", finger " << f + 1;
  }
}

TEST(RightHandSideKernels, BothFingersKinematicsGiveTheBaselineBits) {
  expect_kinematics_as_single(finger_kinematics_both);
}

TEST(RightHandSideKernels, BothContactsGeometryGivesTheBaselineBits) {
  expect_geometry_as_single(contact_geometry_both);
}

}  // namespace
}  // namespace torsim
