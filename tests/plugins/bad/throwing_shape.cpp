#include "bad_plugins.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::test_plugins::ThrowingShape, torsim::PluginKind::Shape, "throwing-ball",
              "1.0.0", "throws once the contact leaves the object's x axis by 1 mm")
