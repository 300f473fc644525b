// What the core tells a contact model about one fingertip–face contact.
// All vectors are in the inertial frame. The core computes every field from
// the state; a model never reads the global state vector.
#pragma once

#include "torsim/types.hpp"

namespace torsim {

struct ContactState {
  int finger = 0;                    ///< 0 for finger 1 (−X face), 1 for finger 2 (+X face)
  double radius = 0;                 ///< r, undeformed fingertip radius [m]
  double penetration = 0;            ///< Δr_i, eq. (7), > 0 in contact [m]
  double penetration_rate = 0;       ///< dΔr_i/dt [m/s]
  double penetration0 = 0;           ///< Δr_i at t = 0 [m]
  double normal_force = 0;           ///< f_i of the normal model (given to torsion models) [N]
  Vec3 normal = Vec3::UnitX();       ///< r_X, the object's X axis [1]
  Vec3 tangent_y = Vec3::UnitY();    ///< r_Y [1]
  Vec3 tangent_z = Vec3::UnitZ();    ///< r_Z [1]
  Vec3 omega_object = Vec3::Zero();  ///< ω, object angular velocity [rad/s]
  Vec3 omega_tip = Vec3::Zero();     ///< J_ωi q̇_i, fingertip angular velocity [rad/s]
  Vec3 qdot = Vec3::Zero();          ///< q̇_i, the finger's joint velocities [rad/s]
  Mat3 J_omega = Mat3::Zero();       ///< J_ωi(q_i(t)) [1]
  Mat3 J_omega0 = Mat3::Zero();      ///< J_ωi(q_i(0)) [1]

  /// The contact area π(2 r Δr − Δr²) of a sphere of radius r cut at depth Δr [m²].
  static double area(double r, double dr) {
    return 3.14159265358979323846 * (2 * r * dr - dr * dr);
  }
};

}  // namespace torsim
