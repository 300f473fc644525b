// Interface of a normal (indentation) contact model.
//
// A normal model gives the scalar force f_i ≥ … pushing fingertip and face
// apart as a function of the penetration Δr_i and its rate. The core applies
// it as the generalized force −f_i ∂Δr_i/∂(q, x, θ), as the paper's
// eqs. (11)–(13) do, so an implementation only returns the scalar.
//
// An implementation must provide:
//   - do_evaluate(): force [N], stored energy V(Δr) [J] with ∂V/∂Δr equal to
//     the force at zero rate, and dissipation rate (force − ∂V/∂Δr)·Δṙ ≥ 0 [W];
//   - optionally do_state_size()/do_initial_state() for internal states the
//     core integrates (their derivatives are written by do_evaluate());
//   - optionally do_claims() and do_state_edges() (contact_model.hpp).
// How to check one: torsim's test kit (torsim/testing/model_checks.hpp) runs
// the finite-difference energy check, the sign of the dissipation and a NaN
// scan over a range of penetrations and rates.
#pragma once

#include "torsim/contact.hpp"
#include "torsim/contact_model.hpp"

namespace torsim {

class TORSIM_API NormalModel : public ContactModel {
 public:
  static constexpr PluginKind kKind = PluginKind::Normal;
  struct Result {
    double force = 0;        ///< f_i [N], along +∂Δr (resisting penetration)
    double energy = 0;       ///< stored elastic energy [J]
    double dissipation = 0;  ///< power dissipated [W], ≥ 0

    /// A law f = f_el(Δr) + f_damp clamped at zero (it never pulls), with
    /// stored energy V (∂V/∂Δr = f_el): the dissipation is (f − f_el) Δṙ.
    static Result clamped(double elastic, double damping, double energy, double rate) {
      Result r;
      r.force = elastic + damping > 0 ? elastic + damping : 0.0;
      r.energy = energy;
      r.dissipation = (r.force - elastic) * rate;
      return r;
    }
  };

  /// Must not allocate: it is called in the right-hand side.
  Result evaluate(const ContactState& c, StateIn z, StateOut zdot) const {
    return do_evaluate(c, z, zdot);
  }

 private:
  PluginKind do_kind() const final { return kKind; }
  virtual Result do_evaluate(const ContactState& c, StateIn z, StateOut zdot) const = 0;
};

}  // namespace torsim
