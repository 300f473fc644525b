#include "../paper/strain_torsion.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::PaperConsistentTorsion, torsim::PluginKind::Torsion,
              "paper-consistent", "1.0.0",
              "the paper's strain potential with J_omega on the finger side (energy-consistent)")
