#include "bad_plugins.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::test_plugins::ThrowingFactory, torsim::PluginKind::Torsion,
              "throwing-factory", "1.0.0", "its constructor throws")
