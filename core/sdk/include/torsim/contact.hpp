// What the core tells a contact model about one fingertip–face contact.
// All vectors are in the inertial frame. The core computes every field from
// the state; a model never reads the global state vector.
#pragma once

#include <array>
#include <cmath>

#include "torsim/types.hpp"

namespace torsim {

/// The most switching functions a contact model may have (TangentialModel::switches()).
inline constexpr int kMaxSwitches = 4;

struct ContactState {
  int finger = 0;                    ///< 0 for finger 1 (−X face), 1 for finger 2 (+X face)
  double radius = 0;                 ///< r, undeformed fingertip radius [m]
  double penetration = 0;            ///< Δr_i, eq. (7), > 0 in contact [m]
  double penetration_rate = 0;       ///< dΔr_i/dt [m/s]
  double penetration0 = 0;           ///< Δr_i at t = 0 [m]
  double normal_force = 0;           ///< f_i of the normal model (given to torsion models) [N]
  /// The contact frame: on the cube's faces r_X, r_Y, r_Z (the object's
  /// axes); on a curved surface (object.shape) the surface normal N
  /// (pointing along +x at finger 1's contact and at finger 2's, as r_X
  /// does), t_Y ∝ (I − N Nᵀ) r_Y and t_Z = N × t_Y [1]
  Vec3 normal = Vec3::UnitX();
  Vec3 tangent_y = Vec3::UnitY();
  Vec3 tangent_z = Vec3::UnitZ();
  /// The object surface's normal curvatures along t_Y and t_Z and its twist
  /// t_Yᵀ S t_Z at the contact (0 on a face; a sphere of radius R: 1/R, 1/R, 0) [1/m]
  Vec3 curvature = Vec3::Zero();
  Vec3 omega_object = Vec3::Zero();  ///< ω, object angular velocity [rad/s]
  Vec3 omega_tip = Vec3::Zero();     ///< J_ωi q̇_i, fingertip angular velocity [rad/s]
  Vec3 qdot = Vec3::Zero();          ///< q̇_i, the finger's joint velocities [rad/s]
  Mat3 J_omega = Mat3::Zero();       ///< J_ωi(q_i(t)) [1]
  Mat3 J_omega0 = Mat3::Zero();      ///< J_ωi(q_i(0)) [1]

  // The friction side of the contact (contact.friction; tangential models).
  double mu = 1.0;  ///< friction coefficient μ of contact.friction [1]
  /// c of the soft-finger limit surface (|F_t|/μf)² + (|M|/(c μ f a))² ≤ 1:
  /// 3π/16 for a Hertzian pressure over the patch, 2/3 for a uniform one [1]
  double patch_c = 3 * 3.14159265358979323846 / 16;
  /// κ of the patch's pressure p ∝ (1 − ρ²/a²)^κ, which gives c: 1/2 for
  /// Hertz's, 0 for a uniform one (an exact limit surface integrates it) [1]
  double patch_exponent = 0.5;
  double patch_radius = 0;  ///< a, the friction patch's radius (HandParams::patch_radius) [m]
  /// A_i v: the relative sliding velocity of the object's and the fingertip's
  /// material points at the contact, along the Pfaffian rows (Y, Z) [m/s]
  Eigen::Vector2d slip_velocity = Eigen::Vector2d::Zero();
  double spin = 0;  ///< r_Xᵀ(ω − J_ωi q̇_i), the relative spin about the normal [rad/s]
  /// ω − J_ωi q̇_i: the object's rotation rate relative to the fingertip [rad/s]
  Vec3 rotation_rate = Vec3::Zero();
  /// The elastic moment the torsion model's strain puts on the patch,
  /// M_e = −∂E/∂θ for a rotation θ of the patch relative to the object [N·m]
  /// (TorsionModel::patch_strain; its r_X part is the spin moment)
  Vec3 strain_moment = Vec3::Zero();
  /// The strain's stiffness and viscous coefficient about the normal and
  /// about an axis in the contact plane (TorsionModel::PatchStrain): its
  /// moment on the patch is M_e + b (ω − J_ωi q̇_i − σ) in each direction, for
  /// a slip rate σ [N·m/rad, N·m·s/rad]
  double strain_stiffness = 0, strain_damping = 0;
  double tilt_stiffness = 0, tilt_damping = 0;
  /// The patch's elastic constants at the operating point t = 0 (fixed for
  /// the run, docs/model.md §8): the normal law's stiffness k_n = ∂f/∂Δr at
  /// Δr_0, the patch radius a_0 there, Poisson's ratio ν (contact.friction.
  /// poisson) and the shear modulus G they imply by Hertz's k_n = 4 G a/(1 − ν),
  /// from which Mindlin's tangential and Lubkin's torsional stiffness follow.
  struct Elastic {
    double normal_stiffness = 0;  ///< k_n [N/m]
    double patch_radius = 0;      ///< a_0 [m]
    double poisson = 0.5;         ///< ν [1]
    double shear_modulus = 0;     ///< G = k_n (1 − ν) / (4 a_0) [Pa]
    /// Mindlin's tangential stiffness 8 G a_0 / (2 − ν) [N/m]
    double mindlin() const { return 8 * shear_modulus * patch_radius / (2 - poisson); }
    /// Lubkin's torsional stiffness 16 G a_0³ / 3 [N·m/rad]
    double lubkin() const {
      return 16 * shear_modulus * patch_radius * patch_radius * patch_radius / 3;
    }
  } elastic;
  /// The branch each of the tangential model's piecewise laws is held on
  /// for this evaluation: +1 its active one (a slider slipping), −1 its
  /// other, 0 the one its state gives (TangentialModel::switches(); set by an
  /// integrator that locates switches, OdeProblem::hold) [1]
  std::array<signed char, kMaxSwitches> held{};
  /// Tangential force at the start (initial_state only): the rolling
  /// constraint force λ_i that holds the object at t = 0 [N]
  Eigen::Vector2d initial_force = Eigen::Vector2d::Zero();

  /// The contact area π(2 r Δr − Δr²) of a sphere of radius r cut at depth Δr [m²].
  static double area(double r, double dr) {
    return 3.14159265358979323846 * (2 * r * dr - dr * dr);
  }
  /// The radius √(2 r Δr − Δr²) of that area (0 out of contact) [m].
  static double contact_radius(double r, double dr) {
    const double a2 = 2 * r * dr - dr * dr;
    return a2 > 0 ? std::sqrt(a2) : 0.0;
  }
};

}  // namespace torsim
