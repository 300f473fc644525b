#include "sphere.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::Sphere, torsim::PluginKind::Shape, "sphere", "1.0.0",
              "a solid ball of radius R: S = (I - n n^T)/R, I = 2/5 m R^2")
