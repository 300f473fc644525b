#include "lumped_quadratic.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::LumpedQuadratic, torsim::PluginKind::Normal, "lumped-quadratic",
              "1.0.0", "Eq. (8): f = k_f dr^2 + c_b pi (2 r dr - dr^2) d(dr)/dt")
