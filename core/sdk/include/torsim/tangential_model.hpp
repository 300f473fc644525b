// Interface of a tangential (friction) contact model: what the contact does
// in the face plane and how its patch slips (docs/model.md §8).
//
// Two families:
//   - a constraint (`rolling`, the paper's Eqs. (4)–(5)): the core keeps
//     A_i v = 0 and solves for the constraint force λ_i; do_constraint()
//     returns true and do_evaluate() is never called;
//   - a compliant patch: the contact carries a tangential force F (2
//     components along the Pfaffian rows, the bodies feel −A_iᵀ F, so F is
//     λ_i's counterpart) from the relative sliding velocity v = A_i v
//     (ContactState::slip_velocity), and transmits the torsion model's strain
//     to the bodies: the moment W it carries (the object feels −W, the finger
//     J_ωiᵀ W) from the strain's elastic moment M_e, its viscous coefficient b
//     and the relative rotation rate ω_rel = ω − J_ωi q̇_i (ContactState::
//     strain_moment, strain_damping, rotation_rate). Where the patch slips it
//     turns relative to the object at a rate σ (Result::slip_rotation): the
//     core relieves the strain by σ (TorsionModel::relieve), the strain and
//     the patch acting in series.
//
// A compliant implementation must provide:
//   - do_evaluate(): F [N], W and σ (3-vectors, inertial frame), its stored
//     energy E [J] and its dissipation D [W], so that
//       F·v + W·ω_rel − M_e·(ω_rel − σ) = dE/dt + D,   D ≥ 0     (passivity)
//     (the power the bodies give the patch, less what goes into the strain;
//     checked by the test kit, torsim/testing/model_checks.hpp). A patch that
//     never slips in rotation carries the strain whole: Result::carry_strain;
//   - do_state_size()/do_initial_state(): its states per contact (the core
//     integrates them; do_evaluate() writes their derivatives). The initial
//     state sees ContactState::initial_force, the rolling force that holds
//     the object at t = 0, so a model can start preloaded instead of sagging;
//   - optionally do_claims() and do_state_edges() (a bristle's deflection at
//     the limit surface; contact_model.hpp).
// The friction coefficient μ, the limit-surface constant c and the patch
// radius a arrive in the ContactState (from `contact.friction`), so the model
// and the friction demand the core reports use one budget.
#pragma once

#include "torsim/contact.hpp"
#include "torsim/contact_model.hpp"

namespace torsim {

class TORSIM_API TangentialModel : public ContactModel {
 public:
  static constexpr PluginKind kKind = PluginKind::Tangential;
  struct Result {
    Eigen::Vector2d force = Eigen::Vector2d::Zero();  ///< F along the rows (Y, Z) [N]
    Vec3 moment = Vec3::Zero();          ///< W, the moment the patch carries [N·m]
    Vec3 slip_rotation = Vec3::Zero();   ///< σ, the object turning relative to the patch [rad/s]
    double energy = 0;                   ///< stored energy [J]
    double dissipation = 0;              ///< power dissipated [W], ≥ 0
    // What the run reports of the patch (not used by the dynamics):
    bool sliding = false;   ///< the friction pair (F, W·r_X) is on its limit surface
    bool tilting = false;   ///< the in-plane moment is at its bound (the patch rolls)
    double slide_speed = 0;  ///< the slider's sliding speed (v less the bristles' rate) [m/s]
    Eigen::Vector2d damper_force = Eigen::Vector2d::Zero();  ///< the viscous share of F [N]
    Vec3 damper_moment = Vec3::Zero();                         ///< the viscous share of W [N·m]
    /// g_k, the switching function of law k < switches(): > 0 on its active branch [1]
    std::array<double, kMaxSwitches> switching{};

    /// A patch that does not slip in rotation: W = M_e + b ω_rel (b about the
    /// normal and in the plane), σ = 0.
    static Vec3 carry_strain(const ContactState& c) {
      const double spin = c.normal.dot(c.rotation_rate);
      return c.strain_moment + c.strain_damping * spin * c.normal +
             c.tilt_damping * (c.rotation_rate - spin * c.normal);
    }
  };

  /// True for the rolling constraint A_i v = 0 (the core solves λ).
  bool constraint() const { return do_constraint(); }
  /// How many switching functions (piecewise laws) the model has per contact.
  int switches() const { return do_switches(); }
  /// Must not allocate: it is called in the right-hand side.
  Result evaluate(const ContactState& c, StateIn z, StateOut zdot) const {
    return do_evaluate(c, z, zdot);
  }

 private:
  PluginKind do_kind() const final { return kKind; }
  virtual bool do_constraint() const { return false; }
  virtual int do_switches() const { return 0; }
  virtual Result do_evaluate(const ContactState& c, StateIn z, StateOut zdot) const = 0;
};

}  // namespace torsim
