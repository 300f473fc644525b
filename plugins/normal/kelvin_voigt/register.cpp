#include "kelvin_voigt.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::KelvinVoigt, torsim::PluginKind::Normal, "kelvin-voigt", "1.0.0",
              "f = k dr + c rate, clamped at zero")
