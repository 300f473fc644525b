#include "elasto_plastic.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::plugins::ElastoPlastic, torsim::PluginKind::Tangential, "elasto-plastic",
              "1.0.0",
              "elasto-plastic bristles in the face plane and a slipping patch about the normal, "
              "coupled by the soft-finger limit surface")
