#include "bad_plugins.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::test_plugins::SegfaultEvaluate, torsim::PluginKind::Torsion,
              "segfault-evaluate", "1.0.0", "crashes (SIGSEGV) when the fingertip spins")
