#include "ellipsoid.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::Ellipsoid, torsim::PluginKind::Shape, "ellipsoid", "1.0.0",
              "a solid ellipsoid of semi-axes a, b, c (the nearest point by a safeguarded Newton root)")
