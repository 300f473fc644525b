#include "bad_plugins.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::test_plugins::ThrowingBox, torsim::PluginKind::Shape, "throwing-box",
              "1.0.0", "a flat-faced cube that throws once the contact leaves the x axis by 1 mm")
