#include "radau5.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::integrators::Radau5, torsim::PluginKind::Integrator, "radau5", "1.0.0",
              "Radau IIA order 5, L-stable, simplified Newton reusing its finite-difference "
              "Jacobian, dense output")
