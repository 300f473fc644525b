// The plugin's one exported entry point: kind, name, version, summary.
#include <torsim/plugin.hpp>

#include "template_spin.hpp"

TORSIM_PLUGIN(my_lab::TemplateSpin, torsim::PluginKind::Torsion, "template-spin", "0.1.0",
              "spin spring-damper about the contact normal (the plugin template)")
