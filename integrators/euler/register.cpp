#include "euler.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::integrators::Euler, torsim::PluginKind::Integrator, "euler", "1.0.0",
              "explicit Euler, order 1, fixed step (Boost.Odeint)")
