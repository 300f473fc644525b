#include "hunt_crossley.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::HuntCrossley, torsim::PluginKind::Normal, "hunt-crossley", "1.0.0",
              "f = k dr^n (1 + 1.5 alpha rate), clamped at zero")
