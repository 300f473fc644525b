// `torsim new-plugin KIND NAME [DIR]` (new_plugin.cpp).
#pragma once

#include <string>
#include <vector>

namespace torsim::app {

/// Writes the project; returns the exit status (throws Error for bad input).
int new_plugin_command(const std::vector<std::string>& args);

}  // namespace torsim::app
