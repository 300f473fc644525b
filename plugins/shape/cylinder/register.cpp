#include "cylinder.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::Cylinder, torsim::PluginKind::Shape, "cylinder", "1.1.0",
              "a solid cylinder of radius R and height H, its axis along z (upright: the fingers on "
              "its side), y (lying: on its side) or x (on its flat caps)")
