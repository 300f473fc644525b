#include "rk4.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::integrators::Rk4, torsim::PluginKind::Integrator, "rk4", "1.0.0",
              "classic Runge-Kutta, order 4, fixed step (Boost.Odeint)")
