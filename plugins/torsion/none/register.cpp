#include "no_torsion.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::NoTorsion, torsim::PluginKind::Torsion, "none", "1.0.0",
              "no torsional interaction")
