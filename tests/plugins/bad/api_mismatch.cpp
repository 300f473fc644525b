// Built with -DTORSIM_PLUGIN_API_VERSION=99: the loader must refuse it.
#include "bad_plugins.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::test_plugins::Quiet, torsim::PluginKind::Torsion, "future-api", "1.0.0",
              "built against a future SDK")
