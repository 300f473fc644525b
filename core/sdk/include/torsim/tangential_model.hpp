// Interface of a tangential (friction) contact model: what the contact does
// in the face plane and how its patch slips (docs/model.md §8).
//
// Two families:
//   - a constraint (`rolling`, the paper's Eqs. (4)–(5)): the core keeps
//     A_i v = 0 and solves for the constraint force λ_i; do_constraint()
//     returns true and do_evaluate() is never called;
//   - a compliant law: the contact carries a tangential force F_t (2
//     components along the Pfaffian rows, the bodies feel −A_iᵀ F_t, so F_t
//     is λ_i's counterpart) from the relative sliding velocity
//     v_slip = A_i v (ContactState::slip_velocity), and may let the patch slip
//     about the normal at a rate σ (Result::spin_slip): the core then relieves
//     the torsion model's strain by σ (TorsionModel::relieve), i.e. the strain
//     and the patch act in series, and the strain's elastic moment M_s
//     (ContactState::strain_moment) is what the patch carries about r_X.
//
// A compliant implementation must provide:
//   - do_evaluate(): F_t [N], σ [rad/s], its stored energy [J] and its
//     dissipation [W], which must include the slip's share M_s σ, so that
//       F_t·v_slip + M_s σ = dE/dt + D,   D ≥ 0            (passivity)
//     (checked by the test kit, torsim/testing/model_checks.hpp);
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
    Eigen::Vector2d force = Eigen::Vector2d::Zero();  ///< F_t along the rows (Y, Z) [N]
    double spin_slip = 0;    ///< σ, rate of the object turning relative to the patch about r_X [rad/s]
    double energy = 0;       ///< stored energy [J]
    double dissipation = 0;  ///< power dissipated [W], ≥ 0, including M_s σ
  };

  /// True for the rolling constraint A_i v = 0 (the core solves λ).
  bool constraint() const { return do_constraint(); }
  /// Must not allocate: it is called in the right-hand side.
  Result evaluate(const ContactState& c, StateIn z, StateOut zdot) const {
    return do_evaluate(c, z, zdot);
  }

 private:
  PluginKind do_kind() const final { return kKind; }
  virtual bool do_constraint() const { return false; }
  virtual Result do_evaluate(const ContactState& c, StateIn z, StateOut zdot) const = 0;
};

}  // namespace torsim
