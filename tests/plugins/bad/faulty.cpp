#include "bad_plugins.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::test_plugins::Faulty, torsim::PluginKind::Torsion, "faulty", "1.0.0",
              "crashes, hangs or allocates without bound once the fingertip spins (param fault)")
