// The paper's controller law (paper_controller.cpp) and its two variants,
// built once: one library of three plugins.
#include "paper_controller.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN_LIBRARY(
    TORSIM_PLUGIN_ENTRY(torsim::plugins::PaperController, torsim::PluginKind::Controller, "paper",
                        "1.0.0",
                        "Eqs. (14)-(17): blind grasp, virtual position/attitude, torsion; joint "
                        "data only"),
    TORSIM_PLUGIN_ENTRY(torsim::plugins::PaperNoTorsionController, torsim::PluginKind::Controller,
                        "paper-no-torsion", "1.0.0", "the paper's controller without u_alpha"),
    TORSIM_PLUGIN_ENTRY(torsim::plugins::OracleController, torsim::PluginKind::Controller,
                        "oracle", "1.0.0",
                        "USES EXTERNAL SENSING: the paper's structure on the true object pose and "
                        "yaw"))
