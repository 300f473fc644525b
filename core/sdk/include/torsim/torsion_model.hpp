// Interface of a torsional (twist) contact model.
//
// A torsion model couples the object's angular velocity ω and the fingertip's
// J_ωi q̇_i. It returns the torque it applies to the object (inertial frame,
// on the right-hand side of eq. (13)) and the generalized force it applies to
// the finger's three joints (right-hand side of eq. (11)). It may also push
// along the contact normal (an extra normal force, e.g. when its stiffness
// depends on the contact area and so on Δr).
//
// An implementation must provide:
//   - do_evaluate(): the forces, the stored energy [J] and the dissipation
//     rate [W]; for an energy-consistent model the power of its forces equals
//     −dE/dt − dissipation (checked by the test kit);
//   - do_state_size()/do_initial_state(): the states it needs (the paper's
//     strain Ω_obj − Ω_qi is three of them); the core integrates them and
//     hands the model its own slice; do_evaluate() writes their derivatives.
//   - optionally, for a strain that a slipping patch relieves (a tangential
//     model that is not `rolling`, tangential_model.hpp): do_slip_coupling()
//     returning Strain, do_patch_strain() (the elastic moment its strain puts
//     on the patch, a 3-vector, its stiffness and its viscous coefficient)
//     and do_relieve() (how a patch slip at rate σ, a 3-vector: the object
//     turning relative to the patch, changes its states). The patch and the
//     strain are then in series: the patch transmits the strain's moment to
//     the bodies (the torques evaluate() returns are not used then: its
//     energy, its state derivatives and its normal force are), and E(z)
//     loses M_e·σ, which the tangential model books as dissipation (checked
//     by the test kit). A model that is itself a friction law of the patch
//     says PatchLaw and cannot be combined with a slipping tangential model;
//     one with no strain says None.
//   - optionally do_claims() and do_state_edges() (contact_model.hpp).
// How to check one: torsim/testing/model_checks.hpp.
#pragma once

#include "torsim/contact.hpp"
#include "torsim/contact_model.hpp"

namespace torsim {

class TORSIM_API TorsionModel : public ContactModel {
 public:
  static constexpr PluginKind kKind = PluginKind::Torsion;
  struct Result {
    Vec3 object_torque = Vec3::Zero();  ///< torque on the object [N·m]
    Vec3 finger_torque = Vec3::Zero();  ///< generalized force on q_i1, q_i2, q_i3 [N·m]
    double normal_force = 0;            ///< extra force along +∂Δr [N]
    double energy = 0;                  ///< stored energy [J]
    double dissipation = 0;             ///< power dissipated [W], ≥ 0

    /// A torque M about the contact normal, equal and opposite: −M r_X on the
    /// object, J_ωiᵀ (M r_X) on the finger.
    static Result spin(const ContactState& c, double M) {
      Result r;
      r.object_torque = -M * c.normal;
      r.finger_torque = c.J_omega.transpose() * (M * c.normal);
      return r;
    }
  };

  /// How the model meets a slipping patch (see the header comment).
  enum class SlipCoupling { PatchLaw, Strain, None };
  /// The strain as the patch sees it: its elastic moment, and its stiffness
  /// and viscous coefficient about the normal and about an axis in the
  /// contact plane (a strain of the spin alone has none in the plane).
  struct PatchStrain {
    Vec3 moment = Vec3::Zero();  ///< M_e = −∂E/∂θ [N·m]
    double stiffness = 0;        ///< ∂(M_e·r_X)/∂θ_n ≥ 0 [N·m/rad]
    double damping = 0;          ///< its viscous coefficient about r_X ≥ 0 [N·m·s/rad]
    double tilt_stiffness = 0;   ///< the same about an in-plane axis [N·m/rad]
    double tilt_damping = 0;     ///< [N·m·s/rad]
  };

  SlipCoupling slip_coupling() const { return do_slip_coupling(); }
  /// The elastic moment the strain puts on the patch. Must not allocate.
  PatchStrain patch_strain(const ContactState& c, StateIn z) const {
    return do_patch_strain(c, z);
  }
  /// Adds the effect of a patch slip at rate sigma [rad/s] (the object
  /// turning relative to the patch, inertial frame) to zdot. Must not allocate.
  void relieve(const ContactState& c, StateIn z, const Vec3& sigma, StateOut zdot) const {
    do_relieve(c, z, sigma, zdot);
  }

  /// Must not allocate: it is called in the right-hand side.
  Result evaluate(const ContactState& c, StateIn z, StateOut zdot) const {
    return do_evaluate(c, z, zdot);
  }

 private:
  PluginKind do_kind() const final { return kKind; }
  virtual Result do_evaluate(const ContactState& c, StateIn z, StateOut zdot) const = 0;
  virtual SlipCoupling do_slip_coupling() const { return SlipCoupling::PatchLaw; }
  virtual PatchStrain do_patch_strain(const ContactState&, StateIn) const { return {}; }
  virtual void do_relieve(const ContactState&, StateIn, const Vec3&, StateOut) const {}
};

}  // namespace torsim
