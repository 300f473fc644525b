// What every contact model (normal, torsion, tangential) may declare besides
// its law: its own states, what it claims about its energy and where its
// states settle. Each kind's header (normal_model.hpp, torsion_model.hpp,
// tangential_model.hpp) adds its evaluate() and says what it must provide.
//
// Optional, all of them:
//   - do_state_size()/do_initial_state(): the states the model needs per
//     contact; the core integrates them and hands the model its own slice,
//     whose derivatives the model's do_evaluate() writes;
//   - do_claims(): passive, conservative (torsim/claims.hpp; both by
//     default), which decide the test kit's checks;
//   - do_state_edges(): for each state, the magnitude it settles at in this
//     contact (a bristle's M_max/σ0), which the kit probes at and past; NaN
//     (the default) for a state with no such edge.
// How to check one: torsim/testing/model_checks.hpp.
#pragma once

#include "torsim/claims.hpp"
#include "torsim/contact.hpp"
#include "torsim/plugin_object.hpp"

namespace torsim {

class TORSIM_API ContactModel : public PluginObject {
 public:
  int state_size() const { return do_state_size(); }
  void initial_state(const ContactState& c, StateOut z) const { do_initial_state(c, z); }
  /// What the model claims about its energy (torsim/claims.hpp).
  ModelClaims claims() const { return do_claims(); }
  /// For each state, the magnitude it settles at in contact c, or NaN.
  void state_edges(const ContactState& c, StateOut edge) const { do_state_edges(c, edge); }

 private:
  virtual int do_state_size() const { return 0; }
  virtual void do_initial_state(const ContactState&, StateOut) const {}
  virtual ModelClaims do_claims() const { return {}; }
  virtual void do_state_edges(const ContactState&, StateOut edge) const { no_edges(edge); }
};

}  // namespace torsim
