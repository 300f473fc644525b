// The strain-potential torsion models (Eqs. 9-13) share one law
// (strain_torsion.cpp), built once: one library of three plugins.
#include "strain_torsion.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN_LIBRARY(
    TORSIM_PLUGIN_ENTRY(torsim::plugins::PaperTorsion, torsim::PluginKind::Torsion, "paper",
                        "1.0.0",
                        "Eqs. (9)-(13) as printed: strain potential, Delta J_omega on the finger side"),
    TORSIM_PLUGIN_ENTRY(torsim::plugins::PaperConsistentTorsion, torsim::PluginKind::Torsion,
                        "paper-consistent", "1.0.0",
                        "the paper's strain potential with J_omega on the finger side "
                        "(energy-consistent)"),
    TORSIM_PLUGIN_ENTRY(torsim::plugins::SpinOnlyTorsion, torsim::PluginKind::Torsion, "spin-only",
                        "1.0.0",
                        "the paper's strain and damping on the spin about the contact normal only"))
