#include "strain_torsion.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::PaperTorsion, torsim::PluginKind::Torsion, "paper", "1.0.0",
              "Eqs. (9)-(13) as printed: strain potential, Delta J_omega on the finger side")
