#include "../paper/paper_controller.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::PaperNoTorsionController, torsim::PluginKind::Controller,
              "paper-no-torsion", "1.0.0", "the paper's controller without u_alpha")
