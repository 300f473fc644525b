#include "torsim/plugin.hpp"
#include "viscous_torsion.hpp"

TORSIM_PLUGIN(torsim::plugins::ViscousTorsion, torsim::PluginKind::Torsion, "viscous", "1.0.0",
              "spin damping b_omega(a) r_X.(omega - J_omega qdot) only, no stored strain")
