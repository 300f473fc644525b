#include "torsim/kinematics.hpp"

#include <cmath>
#include <sstream>

#include "torsim/detail/lanes.hpp"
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
using lanes::lane;
using lanes::Pair;

/// One finger per lane: everything finger_kinematics computes, each
/// expression in the order its Eigen form had (tip_velocity = J0 q̇ and
/// omega = J_ω q̇ term by term, the zero entries included).
template <class T>
struct Kinematics {
  T ca, sa;  ///< cos, sin of q1 + q2
  T tip_x, tip_y, tip_z;
  T j00, j01, j10, j11;  ///< J0's nonzero entries (row, column)
  T tv_x, tv_y, tv_z, tb_x, tb_y, om_x, om_y, om_z, ob_x, ob_y;
  T h00, h01, cor_x, cor_y;
};

template <class T>
[[gnu::always_inline]] inline Kinematics<T> evaluate(double l1, double L, const FingerInertia& in,
                                                     const T (&base)[3], const T (&qd)[3],
                                                     const T& c1, const T& s1, const T& c2,
                                                     const T& s2) {
  Kinematics<T> k;
  const T ad = qd[0] + qd[1];
  const T ca = c1 * c2 - s1 * s2, sa = s1 * c2 + c1 * s2;  // cos, sin of a = q1 + q2
  k.ca = ca, k.sa = sa;
  k.tip_x = base[0] + (l1 * c1 + L * ca);
  k.tip_y = base[1] + (l1 * s1 + L * sa);
  k.tip_z = base[2] + 0.0;
  k.j00 = -l1 * s1 - L * sa;
  k.j01 = -L * sa;
  k.j10 = l1 * c1 + L * ca;
  k.j11 = L * ca;
  const double z = 0.0, one = 1.0;  // J0's and J_ω's constant entries
  k.tv_x = k.j00 * qd[0] + k.j01 * qd[1] + z * qd[2];
  k.tv_y = k.j10 * qd[0] + k.j11 * qd[1] + z * qd[2];
  k.tv_z = z * qd[0] + z * qd[1] + z * qd[2];
  k.tb_x = -l1 * c1 * qd[0] * qd[0] - L * ca * ad * ad;
  k.tb_y = -l1 * s1 * qd[0] * qd[0] - L * sa * ad * ad;
  k.om_x = z * qd[0] + z * qd[1] + ca * qd[2];
  k.om_y = z * qd[0] + z * qd[1] + sa * qd[2];
  k.om_z = one * qd[0] + one * qd[1] + z * qd[2];
  k.ob_x = -sa * ad * qd[2];
  k.ob_y = ca * ad * qd[2];
  k.h00 = in.h_a + 2 * in.h_b * c2;
  k.h01 = in.h_c + in.h_b * c2;
  const T hs = in.h_b * s2;
  k.cor_x = -hs * (2 * qd[0] * qd[1] + qd[1] * qd[1]);
  k.cor_y = hs * qd[0] * qd[0];
  return k;
}

template <int L, class T>
[[gnu::always_inline]] inline void store(const Kinematics<T>& r, const FingerInertia& in,
                                         FingerKinematics& k) {
  k.tip = Vec3(lane<L>(r.tip_x), lane<L>(r.tip_y), lane<L>(r.tip_z));
  k.J0 << lane<L>(r.j00), lane<L>(r.j01), 0, lane<L>(r.j10), lane<L>(r.j11), 0, 0, 0, 0;
  k.Jw << 0, 0, lane<L>(r.ca), 0, 0, lane<L>(r.sa), 1, 1, 0;
  k.tip_velocity = Vec3(lane<L>(r.tv_x), lane<L>(r.tv_y), lane<L>(r.tv_z));
  k.tip_bias = Vec3(lane<L>(r.tb_x), lane<L>(r.tb_y), 0);
  k.omega = Vec3(lane<L>(r.om_x), lane<L>(r.om_y), lane<L>(r.om_z));
  k.omega_bias = Vec3(lane<L>(r.ob_x), lane<L>(r.ob_y), 0);
  const double h01 = lane<L>(r.h01);
  k.H << lane<L>(r.h00), h01, 0, h01, in.h_c, 0, 0, 0, in.i_axis;
  k.coriolis = Vec3(lane<L>(r.cor_x), lane<L>(r.cor_y), 0);
}

}  // namespace

void finger_kinematics(const HandParams& p, const FingerInertia& in, const Vec3& base,
                       const Vec3& q, const Vec3& qd, FingerKinematics& k) {
  const double l1 = p.link_length[0], L = p.link_length[1] + p.link_length[2];
  const double b[3] = {base(0), base(1), base(2)}, qv[3] = {qd(0), qd(1), qd(2)};
  const double c1 = std::cos(q(0)), s1 = std::sin(q(0)), c2 = std::cos(q(1)), s2 = std::sin(q(1));
  store<0>(evaluate<double>(l1, L, in, b, qv, c1, s1, c2, s2), in, k);
}

TORSIM_AVX_CLONES void finger_kinematics_both(const HandParams& p, const FingerInertia& in,
                            const std::array<Vec3, 2>& base,
                            const std::array<Vec3, 2>& q, const std::array<Vec3, 2>& qd,
                            std::array<FingerKinematics, 2>& k) {
  const double l1 = p.link_length[0], L = p.link_length[1] + p.link_length[2];
  const Pair b[3] = {Pair{base[0](0), base[1](0)}, Pair{base[0](1), base[1](1)},
                     Pair{base[0](2), base[1](2)}};
  const Pair qv[3] = {Pair{qd[0](0), qd[1](0)}, Pair{qd[0](1), qd[1](1)}, Pair{qd[0](2), qd[1](2)}};
  const Pair c1{std::cos(q[0](0)), std::cos(q[1](0))}, s1{std::sin(q[0](0)), std::sin(q[1](0))};
  const Pair c2{std::cos(q[0](1)), std::cos(q[1](1))}, s2{std::sin(q[0](1)), std::sin(q[1](1))};
  const Kinematics<Pair> r = evaluate<Pair>(l1, L, in, b, qv, c1, s1, c2, s2);
  store<0>(r, in, k[0]);
  store<1>(r, in, k[1]);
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
