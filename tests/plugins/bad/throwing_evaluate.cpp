#include "bad_plugins.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::test_plugins::ThrowingEvaluate, torsim::PluginKind::Torsion,
              "throwing-evaluate", "1.0.0", "throws when the fingertip spins")
