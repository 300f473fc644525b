#include "hertz.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::Hertz, torsim::PluginKind::Normal, "hertz", "1.0.0",
              "Hertz sphere-plane f = 4/3 E* sqrt(r) dr^1.5 (1 + 1.5 alpha rate), no pull")
