#include "rodas.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::integrators::Rodas, torsim::PluginKind::Integrator, "rodas", "1.0.0",
              "Rosenbrock RODAS 4(3), L-stable, adaptive, finite-difference Jacobian, dense output")
