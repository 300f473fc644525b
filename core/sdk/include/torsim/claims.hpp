// What a model claims about its energy, and what the test kit holds it to.
//
// A model states its claims by overriding do_claims(); the test kit
// (torsim/testing/model_checks.hpp) decides from them which checks apply:
//   passive       its reported dissipation D is never negative, at every
//                 state it can reach (check `passivity`);
//   conservative  its reported energy E and dissipation D balance the power
//                 its forces exchange with the hand, dE/dt = P_in − D, at
//                 every state (check `energy_balance`, by finite differences
//                 of E along a consistent motion).
// Both are claimed by default: a model that does not meet one says so (the
// paper's Eq. (11) torsion is not the gradient of its strain energy, so it
// claims conservative = false), and the kit then skips that check. Together
// they mean the model creates no energy: a passive claim alone only checks
// the sign of the D the model reports.
#pragma once

#include <limits>
#include <span>

namespace torsim {

struct ModelClaims {
  bool passive = true;       ///< D ≥ 0 at every reachable state
  bool conservative = true;  ///< dE/dt = P_in − D with the reported E and D
};

/// The default of do_state_edges(): no state has a declared edge.
inline void no_edges(std::span<double> edge) {
  for (double& e : edge) e = std::numeric_limits<double>::quiet_NaN();
}

}  // namespace torsim
