// `torsim run` (run_command.cpp): in the executable, with torsim::core alone.
#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace torsim::app {

/// `torsim run CONFIG [options]` with `args` after `run`; main() was entered
/// at `main_entered` (for --timings). Returns the exit code; throws what
/// app::guarded() reports.
int run_command(const std::vector<std::string>& args,
                std::chrono::steady_clock::time_point main_entered);

}  // namespace torsim::app
