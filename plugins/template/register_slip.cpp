// The plugin's one exported entry point: kind, name, version, summary.
#include <torsim/plugin.hpp>

#include "template_slip.hpp"

TORSIM_PLUGIN(my_lab::TemplateSlip, torsim::PluginKind::Tangential, "template-slip", "0.1.0",
              "bristle patch sliding in the face plane (the tangential plugin template)")
