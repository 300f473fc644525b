// Interface of a hand controller.
//
// A controller sees the fingers only: joint angles and velocities, and what
// the hand's forward kinematics makes of them (fingertip centres, their
// velocities, the Jacobians). It never sees the object. It returns the joint
// torques u_i, its potential energy (for the energy audit) and the power its
// damping dissipates.
//
// An implementation must provide do_evaluate(); u must be −∂V/∂q plus a
// dissipative term whose power is −dissipation, and potential_rate the
// explicit change of V as the setpoints move (Σ ∂V/∂setpoint · rate), for
// the energy audit to close: the core books ∫ potential_rate dt (and the
// jump of V at a setpoint step) as work done on the system.
#pragma once

#include <array>

#include "torsim/claims.hpp"
#include "torsim/plugin_object.hpp"
#include "torsim/types.hpp"

namespace torsim {

/// What a controller knows about one finger (joint data and kinematics).
struct FingerSense {
  Vec3 q = Vec3::Zero();             ///< joint angles [rad]
  Vec3 qdot = Vec3::Zero();          ///< joint velocities [rad/s]
  Vec3 tip = Vec3::Zero();           ///< fingertip centre x_0i [m]
  Vec3 tip_velocity = Vec3::Zero();  ///< ẋ_0i [m/s]
  Mat3 J0 = Mat3::Zero();            ///< ∂x_0i/∂q_i [m]
  Mat3 J_omega = Mat3::Zero();       ///< J_ωi [1]
};

/// The object's true state: given only to a controller that declares it
/// uses external sensing (uses_object_sensing()), e.g. the `oracle`.
struct ObjectSense {
  Vec3 position = Vec3::Zero();  ///< x [m]
  Vec3 velocity = Vec3::Zero();  ///< ẋ [m/s]
  Mat3 R = Mat3::Identity();     ///< attitude (r_X, r_Y, r_Z)
  Vec3 omega = Vec3::Zero();     ///< ω [rad/s]
};

/// The task's setpoints at one instant, and how fast they move (ramps).
struct Setpoint {
  Vec3 position = Vec3::Zero();          ///< x_d [m]
  double attitude = 0;                   ///< θ_d [rad]
  std::array<double, 2> torsion{};       ///< q_13d, q_23d [rad]
  double grasp_force = 0;                ///< f_d [N]
  Vec3 position_rate = Vec3::Zero();     ///< dx_d/dt [m/s]
  double attitude_rate = 0;              ///< dθ_d/dt [rad/s]
  std::array<double, 2> torsion_rate{};  ///< dq_i3d/dt [rad/s]
  double grasp_force_rate = 0;           ///< df_d/dt [N/s]
  bool operator==(const Setpoint&) const = default;
};

class TORSIM_API Controller : public PluginObject {
 public:
  static constexpr PluginKind kKind = PluginKind::Controller;
  struct Result {
    std::array<Vec3, 2> u{Vec3::Zero(), Vec3::Zero()};  ///< joint torques [N·m]
    double potential = 0;                               ///< controller potential energy [J]
    double dissipation = 0;     ///< power absorbed by its damping [W], ≥ 0
    double potential_rate = 0;  ///< ∂V/∂t through the moving setpoints [W]
  };
  /// Must not allocate: it is called in the right-hand side. `object` is
  /// null unless the controller uses external sensing.
  Result evaluate(const std::array<FingerSense, 2>& fingers, const Setpoint& sp,
                  const ObjectSense* object = nullptr) const {
    return do_evaluate(fingers, sp, object);
  }
  /// True for a controller that reads the object's state (not the paper's premise).
  bool uses_object_sensing() const { return do_uses_object_sensing(); }
  /// What the controller claims about its energy (torsim/claims.hpp): passive,
  /// D ≥ 0; conservative, dV/dt = −u·q̇ − D along any motion of the joints.
  ModelClaims claims() const { return do_claims(); }

 private:
  PluginKind do_kind() const final { return kKind; }
  virtual Result do_evaluate(const std::array<FingerSense, 2>& fingers, const Setpoint& sp,
                             const ObjectSense* object) const = 0;
  virtual bool do_uses_object_sensing() const { return false; }
  virtual ModelClaims do_claims() const { return {}; }
};

}  // namespace torsim
