// The right-hand side's kernels as the right-hand side runs them (in the AVX
// clone where this CPU has it, torsim/detail/avx_clones.hpp):
// finger_kinematics_both and contact_geometry_both give, bit for bit, the
// plain Eigen forms below, compiled here for the baseline x86-64 (the forms
// the paper run's fingerprints were written with), for each finger in turn.
// Not a tolerance: the run's results are the same on a CPU without AVX only
// if every entry is. (A NaN's sign and payload are not specified by C++ and
// may differ; only "NaN" is compared for those.)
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

// ---- The reference forms (Eigen expressions; the order Eigen evaluates them
// in is the order the kernels must keep).

void reference_kinematics(const HandParams& p, const FingerInertia& in, const Vec3& base,
                          const Vec3& q, const Vec3& qd, FingerKinematics& k) {
  const double l1 = p.link_length[0], L = p.link_length[1] + p.link_length[2];
  const double ad = qd(0) + qd(1);
  const double c1 = std::cos(q(0)), s1 = std::sin(q(0)), c2 = std::cos(q(1)), s2 = std::sin(q(1));
  const double ca = c1 * c2 - s1 * s2, sa = s1 * c2 + c1 * s2;
  k.tip = base + Vec3(l1 * c1 + L * ca, l1 * s1 + L * sa, 0);
  k.J0 << -l1 * s1 - L * sa, -L * sa, 0, l1 * c1 + L * ca, L * ca, 0, 0, 0, 0;
  k.Jw << 0, 0, ca, 0, 0, sa, 1, 1, 0;
  k.tip_velocity = k.J0 * qd;
  k.tip_bias = Vec3(-l1 * c1 * qd(0) * qd(0) - L * ca * ad * ad,
                    -l1 * s1 * qd(0) * qd(0) - L * sa * ad * ad, 0);
  k.omega = k.Jw * qd;
  k.omega_bias = Vec3(-sa * ad * qd(2), ca * ad * qd(2), 0);
  k.H << in.h_a + 2 * in.h_b * c2, in.h_c + in.h_b * c2, 0, in.h_c + in.h_b * c2, in.h_c, 0, 0, 0,
      in.i_axis;
  const double hs = in.h_b * s2;
  k.coriolis = Vec3(-hs * (2 * qd(0) * qd(1) + qd(1) * qd(1)), hs * qd(0) * qd(0), 0);
}

void reference_geometry(int finger, const HandParams& p, const Mat3& R, const Vec3& x,
                        const Vec3& xd, const Vec3& w, const FingerKinematics& fk,
                        ContactGeometry& g) {
  const double s = finger == 0 ? -1.0 : 1.0;
  const Vec3 rX = R.col(0), rY = R.col(1), rZ = R.col(2);
  const Vec3 dc = x - fk.tip;
  g.side = s;
  g.penetration = p.tip_radius + p.half_width() + s * rX.dot(dc);
  g.Y = -rY.dot(dc);
  g.Z = -rZ.dot(dc);
  g.rho = p.tip_radius - g.penetration;
  const Vec3 n = -s * rX;
  g.point = fk.tip + g.rho * n;
  const Vec3 d = g.point - x;
  const int qc = 3 * finger, other = 3 - qc;
  g.grad_penetration.segment<3>(other).setZero();
  g.grad_penetration.segment<3>(qc) = -s * (fk.J0.transpose() * rX);
  g.grad_penetration.segment<3>(6) = s * rX;
  g.grad_penetration.segment<3>(9) = s * rX.cross(dc);
  g.penetration_rate = s * ((w.cross(rX)).dot(dc) + rX.dot(xd - fk.tip_velocity));
  const Vec3 cy = -s * rY, cz = s * rZ;
  g.row_y.segment<3>(other).setZero();
  g.row_z.segment<3>(other).setZero();
  g.row_y.segment<3>(qc) = -fk.J0.transpose() * cy + g.rho * fk.Jw.transpose() * cy.cross(n);
  g.row_z.segment<3>(qc) = -fk.J0.transpose() * cz + g.rho * fk.Jw.transpose() * cz.cross(n);
  g.row_y.segment<3>(6) = cy;
  g.row_z.segment<3>(6) = cz;
  g.row_y.segment<3>(9) = -cy.cross(d);
  g.row_z.segment<3>(9) = -cz.cross(d);
  const Vec3 wt = fk.omega;
  const Vec3 v_rel = xd + w.cross(d) - fk.tip_velocity - g.rho * wt.cross(n);
  const double rho_dot = -g.penetration_rate;
  const Vec3 n_dot = -s * w.cross(rX);
  const Vec3 d_dot = fk.tip_velocity - xd + rho_dot * n + g.rho * n_dot;
  const Vec3 v_rel_dot = w.cross(d_dot) - fk.tip_bias - rho_dot * wt.cross(n) -
                         g.rho * fk.omega_bias.cross(n) - g.rho * wt.cross(n_dot);
  g.bias_y = w.cross(cy).dot(v_rel) + cy.dot(v_rel_dot);
  g.bias_z = w.cross(cz).dot(v_rel) + cz.dot(v_rel_dot);
}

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
using GeometryBoth = void (*)(const HandParams&, const Mat3&, const Vec3&, const Vec3&, const Vec3&,
                              const std::array<FingerKinematics, 2>&,
                              std::array<ContactGeometry, 2>&);

void expect_kinematics_as_reference(KinematicsBoth both) {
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
    for (int f = 0; f < 2; ++f) {
      FingerKinematics ref;
      reference_kinematics(p, in, s.base[f], s.q[f], s.qd[f], ref);
      const std::string d1 = differs(ref, single[f]), d2 = differs(ref, both_out[f]);
      ASSERT_EQ(d1, "") << "finger_kinematics, draw " << i << ", finger " << f + 1;
      ASSERT_EQ(d2, "") << "finger_kinematics_both, draw " << i << ", finger " << f + 1;
    }
  }
}

void expect_geometry_as_reference(GeometryBoth both) {
  std::mt19937_64 gen(12);
  HandParams p;
  const FingerInertia in = FingerInertia::from(p);
  for (int i = 0; i < kDraws; ++i) {
    const Inputs s = draw(gen, i);
    std::array<FingerKinematics, 2> fk;
    for (int f = 0; f < 2; ++f) reference_kinematics(p, in, s.base[f], s.q[f], s.qd[f], fk[f]);
    if (i % 2) {  // not only the hand's structure: any J0, Jw and rates
      std::normal_distribution<double> n(0, 1);
      for (FingerKinematics& k : fk)
        for (double* m : {k.J0.data(), k.Jw.data()})
          for (int e = 0; e < 9; ++e) m[e] = (e + i) % 4 == 0 ? 0.0 : n(gen);
    }
    std::array<ContactGeometry, 2> single, both_out;
    for (int f = 0; f < 2; ++f) contact_geometry(f, p, s.R, s.x, s.xd, s.w, fk[f], single[f]);
    both(p, s.R, s.x, s.xd, s.w, fk, both_out);
    for (int f = 0; f < 2; ++f) {
      ContactGeometry ref;
      reference_geometry(f, p, s.R, s.x, s.xd, s.w, fk[f], ref);
      const std::string d1 = differs(ref, single[f]), d2 = differs(ref, both_out[f]);
      ASSERT_EQ(d1, "") << "contact_geometry, draw " << i << ", finger " << f + 1;
      ASSERT_EQ(d2, "") << "contact_geometry_both, draw " << i << ", finger " << f + 1;
    }
  }
}

TEST(RightHandSideKernels, FingerKinematicsGiveTheBaselineBitsOfTheEigenForm) {
  expect_kinematics_as_reference(finger_kinematics_both);
}

TEST(RightHandSideKernels, ContactGeometryGivesTheBaselineBitsOfTheEigenForm) {
  expect_geometry_as_reference(contact_geometry_both);
}

}  // namespace
}  // namespace torsim
