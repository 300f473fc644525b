// Finger kinematics and inertia (docs/model.md §1).
//
// Finger i: joints q_i1, q_i2 about +z, torsional joint q_i3 about the distal
// link's axis e(a), a = q_i1 + q_i2. Links 2 and 3 are collinear; the
// hemispheric fingertip's centre sits at the end of link 3:
//   x_0i = b_i + l1 e(q_i1) + (l2 + l3) e(a),  e(φ) = (cos φ, sin φ, 0).
// Links are uniform rods for rotation about z (I = m l²/12 about their
// centres); link 3 spins about its own axis as a solid cylinder of radius r
// (I_axis = m3 r²/2). Links 2 and 3 form one rigid body in the plane, so
// H_i = blockdiag(H_planar(q_i2), I_axis).
#pragma once

#include <array>

#include "torsim/export.hpp"
#include "torsim/hand.hpp"

namespace torsim {

struct FingerInertia {
  double h_a = 0, h_b = 0,
         h_c = 0;     ///< H11 = h_a + 2 h_b cos q2, H12 = h_c + h_b cos q2, H22 = h_c
  double i_axis = 0;  ///< H33 [kg·m²]
  static FingerInertia from(const HandParams& p);
};

struct FingerKinematics {
  Vec3 tip;           ///< x_0i [m]
  Vec3 tip_velocity;  ///< ẋ_0i = J_0i q̇_i [m/s]
  Vec3 tip_bias;      ///< J̇_0i q̇_i [m/s²]
  Vec3 omega;         ///< J_ωi q̇_i [rad/s]
  Vec3 omega_bias;    ///< J̇_ωi q̇_i [rad/s²]
  Mat3 J0;            ///< ∂x_0i/∂q_i [m]
  Mat3 Jw;            ///< J_ωi [1]
  Mat3 H;             ///< joint-space inertia [kg·m²]
  Vec3 coriolis;      ///< (½Ḣ + S) q̇ [N·m]
};

/// J_ωi(q) = [[0, 0, cos a], [0, 0, sin a], [1, 1, 0]].
TORSIM_API Mat3 omega_jacobian(const Vec3& q);

/// The finger's kinematics at q, q̇.
TORSIM_API void finger_kinematics(const HandParams& p, const FingerInertia& in, const Vec3& base,
                                  const Vec3& q, const Vec3& qd, FingerKinematics& out);

/// Both fingers at once, k[i] from base[i], q[i], qd[i]: finger_kinematics for
/// each (in the AVX clone where the CPU has it: torsim/detail/avx_clones.hpp).
TORSIM_API void finger_kinematics_both(const HandParams& p, const FingerInertia& in,
                                       const std::array<Vec3, 2>& base,
                                       const std::array<Vec3, 2>& q,
                                       const std::array<Vec3, 2>& qd,
                                       std::array<FingerKinematics, 2>& k);

/// Kinetic energy ½ q̇ᵀ H q̇ of one finger [J].
inline double finger_kinetic_energy(const FingerKinematics& k, const Vec3& qd) {
  return 0.5 * qd.dot(k.H * qd);
}

/// Planar inverse kinematics of the tip centre: the (q1, q2) reaching `tip`
/// with the elbow sign of `elbow` (sign of q2). Throws torsim::Error if the
/// point is out of reach.
TORSIM_API Eigen::Vector2d finger_ik(const HandParams& p, const Vec3& base, const Vec3& tip,
                                     double elbow);

}  // namespace torsim
