#include "lugre_spin.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::LugreSpin, torsim::PluginKind::Torsion, "lugre-spin", "1.0.0",
              "LuGre bristle model of the spin, bounded by the patch's friction limits")
