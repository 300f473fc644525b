// Tangential model `rolling`: the paper's contact, rolling without slipping.
//
//   A_i v = 0   (the Pfaffian rows Y_i, Z_i of Eqs. (4)–(5), docs/model.md §2)
// enforced by the core as a constraint with velocity-level stabilization;
// the constraint force λ_i = (λ_Yi, λ_Zi) [N] is what the contact carries
// (the run file's `rolling_force`). The contact never slips, whatever the
// friction demand (which the core reports against contact.friction.mu).
// No parameters, no states. Reference: Tahara, Maruta & Yamamoto, Eqs. (1)–(5).
#pragma once

#include <vector>

#include "torsim/params.hpp"
#include "torsim/tangential_model.hpp"

namespace torsim::plugins {

class Rolling final : public TangentialModel {
 public:
  explicit Rolling(const ParamSet&) {}
  static std::vector<ParamSpec> params() { return {}; }

 private:
  bool do_constraint() const override { return true; }
  Result do_evaluate(const ContactState&, StateIn, StateOut) const override { return {}; }
};

}  // namespace torsim::plugins
