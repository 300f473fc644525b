// A second torsion plugin named "paper": a conflict with the in-tree one.
#include "bad_plugins.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::test_plugins::Quiet, torsim::PluginKind::Torsion, "paper", "9.9.9",
              "an impostor")
