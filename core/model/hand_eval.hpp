// What one evaluation of the hand computes, stage by stage, and the stages'
// helpers shared by the files of core/model/ (internal to the engine).
#pragma once

#include <array>

#include "torsim/hand_system.hpp"

namespace torsim {

struct HandSystem::Eval {
  // kinematics (stage_kinematics)
  Eigen::Quaterniond quat_raw;
  Mat3 R;
  Vec3 x, xd, w;
  Vec12 v;
  std::array<Vec3, kFingers> q, qd;  ///< each finger's joint angles and velocities
  std::array<FingerKinematics, kFingers> fk;
  std::array<ContactGeometry, kFingers> g;
  // model forces (stage_model_forces, model_forces.cpp)
  Controller::Result cr;
  Vec12 Q;  ///< generalized forces F − h, the right-hand side of Eqs. (11)–(13)
  Vec3 Iw;
  double dissipation = 0, contact_energy = 0;
  std::array<double, kFingers> force{}, strain{}, spin_moment{}, spin_slip{};
  std::array<Eigen::Vector2d, kFingers> tangential_force, slip, tilt_moment;
  std::array<PatchReport, kFingers> patch;
  bool rolling = true;
  // constraint solve (stage_constraint_solve, constraint_solve.cpp)
  Eigen::Vector4d Av, lambda;
  Vec12 vdot;
};

namespace model_detail {

// ---- contact_assembly.cpp

/// What contact i's models see, from the contact's geometry g (its contact
/// frame among them), the object's angular velocity w and finger i's
/// kinematics fk (its J_ω, J_ω q̇) and joint velocities qdot, with the friction budget of p (μ, c, the
/// patch radius a). The one place a ContactState's per-evaluation fields are
/// set; the run's fixed ones (finger, radius, penetration0, J_omega0) are set
/// once (HandSystem's constructor and initial_state()), the strain's moment
/// by the torsion model and the initial force by initial_tangential_state().
void assemble_contact(ContactState& c, const HandParams& p, const ContactGeometry& g,
                      const Vec3& w, const FingerKinematics& fk, const Vec3& qdot);

/// The Pfaffian matrix A (rows 2i, 2i + 1: contact i's Y and Z rows) and Ȧv.
void assemble_constraints(const std::array<ContactGeometry, kFingers>& g,
                          Eigen::Matrix<double, 4, 12>& A, Eigen::Vector4d& bias);

// ---- constraint_solve.cpp

/// M⁻¹ in block form: finger joint blocks, object translation, object rotation.
struct InverseMass {
  std::array<Mat3, 2> finger;
  double inv_mass = 0;
  Mat3 rot;
  /// M⁻¹ of the hand at its fingers' inertia H_i and the cube's 1/m and 1/ibar.
  static InverseMass of(const std::array<FingerKinematics, kFingers>& fk, double inv_mass,
                        double inv_ibar);
  template <int N>
  Eigen::Matrix<double, 12, N> apply(const Eigen::Matrix<double, 12, N>& b) const {
    Eigen::Matrix<double, 12, N> r;
    r.template middleRows<3>(0).noalias() = finger[0] * b.template middleRows<3>(0);
    r.template middleRows<3>(3).noalias() = finger[1] * b.template middleRows<3>(3);
    r.template middleRows<3>(6) = inv_mass * b.template middleRows<3>(6);
    r.template middleRows<3>(9).noalias() = rot * b.template middleRows<3>(9);
    return r;
  }
};

/// The rolling constraint solve (Eq. (4) with γ-stabilization):
/// λ = (A M⁻¹ Aᵀ)⁻¹ (A M⁻¹ Q + Ȧv + γ A v), v̇ = M⁻¹ (Q − Aᵀ λ), and A v.
void constrained_acceleration(const InverseMass& Minv, const Eigen::Matrix<double, 4, 12>& A,
                              const Eigen::Vector4d& bias, const Vec12& Q, const Vec12& v,
                              double gamma, Vec12& vdot, Eigen::Vector4d& lambda,
                              Eigen::Vector4d& Av);

}  // namespace model_detail
}  // namespace torsim
