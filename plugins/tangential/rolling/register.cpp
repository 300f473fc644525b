#include "rolling.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::Rolling, torsim::PluginKind::Tangential, "rolling", "1.0.0",
              "rolling without slipping: the paper's constraint A_i v = 0 (Eqs. 4-5)")
