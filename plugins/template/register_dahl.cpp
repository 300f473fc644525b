// The second example's entry point (docs/writing-plugins.md).
#include <torsim/plugin.hpp>

#include "dahl_spin.hpp"

TORSIM_PLUGIN(my_lab::DahlSpin, torsim::PluginKind::Torsion, "dahl-spin", "0.1.0",
              "Dahl spin friction about the contact normal (the guide's model with a state)")
