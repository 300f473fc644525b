#include "../paper/strain_torsion.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::SpinOnlyTorsion, torsim::PluginKind::Torsion, "spin-only", "1.0.0",
              "the paper's strain and damping on the spin about the contact normal only")
