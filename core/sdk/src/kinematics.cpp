#include "torsim/kinematics.hpp"

#include <cmath>
#include <sstream>

#include "torsim/detail/avx_clones.hpp"
#include "torsim/error.hpp"

namespace torsim {

FingerInertia FingerInertia::from(const HandParams& p) {
  const double l1 = p.link_length[0], l2 = p.link_length[1], l3 = p.link_length[2];
  const double m1 = p.link_mass[0], m2 = p.link_mass[1], m3 = p.link_mass[2];
  // Links 2 + 3 as one planar body B hinged at joint 2.
  const double mb = m2 + m3;
  const double c = (m2 * 0.5 * l2 + m3 * (l2 + 0.5 * l3)) / mb;  // COM distance from joint 2
  const double ib = m2 * l2 * l2 / 12 + m2 * std::pow(0.5 * l2 - c, 2) + m3 * l3 * l3 / 12 +
                    m3 * std::pow(l2 + 0.5 * l3 - c, 2);
  FingerInertia f;
  f.h_c = ib + mb * c * c;
  f.h_b = mb * l1 * c;
  f.h_a = m1 * l1 * l1 / 3 + f.h_c + mb * l1 * l1;
  f.i_axis = 0.5 * m3 * p.tip_radius * p.tip_radius;
  return f;
}

Mat3 omega_jacobian(const Vec3& q) {
  const double a = q(0) + q(1);
  Mat3 J;
  J << 0, 0, std::cos(a), 0, 0, std::sin(a), 1, 1, 0;
  return J;
}

namespace {
/// The kinematics of one finger (inlined into both callers).
[[gnu::always_inline]] inline void kinematics(const HandParams& p, const FingerInertia& in,
                                              const Vec3& base, const Vec3& q, const Vec3& qd,
                                              FingerKinematics& k) {
  const double l1 = p.link_length[0], L = p.link_length[1] + p.link_length[2];
  const double ad = qd(0) + qd(1);
  const double c1 = std::cos(q(0)), s1 = std::sin(q(0)), c2 = std::cos(q(1)), s2 = std::sin(q(1));
  const double ca = c1 * c2 - s1 * s2, sa = s1 * c2 + c1 * s2;  // cos, sin of a = q1 + q2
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
}  // namespace

void finger_kinematics(const HandParams& p, const FingerInertia& in, const Vec3& base,
                       const Vec3& q, const Vec3& qd, FingerKinematics& k) {
  kinematics(p, in, base, q, qd, k);
}

TORSIM_AVX_CLONES void finger_kinematics_both(const HandParams& p, const FingerInertia& in,
                                              const std::array<Vec3, 2>& base,
                                              const std::array<Vec3, 2>& q,
                                              const std::array<Vec3, 2>& qd,
                                              std::array<FingerKinematics, 2>& k) {
  for (int i = 0; i < 2; ++i) kinematics(p, in, base[i], q[i], qd[i], k[i]);
}

Eigen::Vector2d finger_ik(const HandParams& p, const Vec3& base, const Vec3& tip, double elbow) {
  const double l1 = p.link_length[0], L = p.link_length[1] + p.link_length[2];
  const Vec3 d = tip - base;
  const double r2 = d.x() * d.x() + d.y() * d.y();
  const double c2 = (r2 - l1 * l1 - L * L) / (2 * l1 * L);
  if (c2 < -1 || c2 > 1) {
    std::ostringstream m;
    m << "finger based at (" << base.x() << ", " << base.y() << ") cannot reach the tip position ("
      << tip.x() << ", " << tip.y() << "): distance " << std::sqrt(r2) << " m, reach ["
      << std::abs(l1 - L) << ", " << l1 + L << "] m";
    throw Error(m.str());
  }
  const double q2 = (elbow >= 0 ? 1 : -1) * std::acos(c2);
  const double q1 = std::atan2(d.y(), d.x()) - std::atan2(L * std::sin(q2), l1 + L * std::cos(q2));
  return {q1, q2};
}

}  // namespace torsim
