#include "box.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::Box, torsim::PluginKind::Shape, "box", "1.0.0",
              "a box of edges x, y, z (the default: the paper's 48 mm cube), touched on its x faces")
