#include "coulomb_patch.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::CoulombPatch, torsim::PluginKind::Torsion, "coulomb-patch", "1.0.0",
              "spin Coulomb friction of the patch, M_max = c_p mu a f, tanh-regularized")
