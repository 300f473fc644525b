#include "paper_controller.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::PaperController, torsim::PluginKind::Controller, "paper", "1.0.0",
              "Eqs. (14)-(17): blind grasp, virtual position/attitude, torsion; joint data only")
