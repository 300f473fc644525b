// A manifest that disagrees with its file (built with -DBAD_KIND and -DBAD_NAME):
// the loader must refuse it with both names.
#include "bad_plugins.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::test_plugins::Quiet, torsim::PluginKind::BAD_KIND, BAD_NAME, "1.0.0",
              "a manifest that disagrees with its file name")
