#include "../paper/paper_controller.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::OracleController, torsim::PluginKind::Controller, "oracle", "1.0.0",
              "USES EXTERNAL SENSING: the paper's structure on the true object pose and yaw")
