#include "dopri5.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::integrators::Dopri5, torsim::PluginKind::Integrator, "dopri5", "1.0.0",
              "Dormand-Prince 5(4), adaptive step with error control (Boost.Odeint)")
