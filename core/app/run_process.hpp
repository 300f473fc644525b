// `torsim run` in a process of its own (run_process.cpp), watched by the one
// the user started, as a study's runs are: whatever the run's process does —
// a plugin that calls exit() or _Exit(), a kill -9 or the out-of-memory
// killer — the watching process says what happened, removes the unfinished
// OUT.tmp and exits non-zero; only a run that came back through the command
// gives its own exit status.
//
// Signals: SIGINT and SIGTERM sent to the watching process (kill, Slurm) are
// passed on to the run's; a terminal's Ctrl-C reaches both already and is not
// passed again. The run's process dies with the watching one (SIGHUP as its
// parent-death signal: OUT.tmp removed, exit 129).
#pragma once

#include <functional>
#include <string>

namespace torsim::app {

/// Runs `command` in a child process and returns the exit status main()
/// should give (a fatal signal of the child is raised again here).
int in_run_process(const std::function<int()>& command);

/// In the run's process: the file it streams to now ("" once finished), which
/// the watching process removes if the run's process ends without finishing.
void run_process_streams_to(const std::string& temporary);
/// In the run's process: the plugins it has loaded (named if it leaves early).
void run_process_loaded(const std::string& plugins);

}  // namespace torsim::app
