// Worker processes for a study (internal to the core): each run executes in
// a forked child, so a plugin that crashes, hangs or allocates without bound
// costs that run only.
//
// The pool forks `jobs` children of the calling process after everything a
// run needs is loaded (configs, plugins), and hands them task numbers over a
// pipe. A child computes the task, replies with its bytes (a run's record),
// and waits for the next. The parent, one thread, receives the replies and
// is the only process that touches HDF5: a child never returns from its
// loop, it leaves with _exit() (no atexit handler, no HDF5 close).
//
// What the parent records when a child does not reply:
//   crashed        the child died of a signal (SIGSEGV, SIGABRT, ...) or exited;
//                  the plugin running at that moment is named (the child's
//                  fatal-signal handler writes running_plugin() into a page
//                  shared with the parent);
//   timeout        the task ran longer than `timeout_s`: the child is asked
//                  (SIGUSR1) which plugin runs, then killed (SIGKILL);
//   out_of_memory  not here: the child's address space is limited to
//                  `memory_mb` (RLIMIT_AS), so an allocation past it throws
//                  std::bad_alloc inside the child, which records the run.
// A dead child is replaced by a new fork before the next task.
//
// Ctrl-C and SIGTERM reach the children too (one process group, or Slurm's
// step): children ignore them and finish their task; the parent stops
// handing out tasks once `*stop` is set. If the parent dies, the kernel
// kills the children (PR_SET_PDEATHSIG).
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>

#include "torsim/status.hpp"

namespace torsim::study_detail {

/// Why a task did not come back.
struct Fault {
  RunStatus status = RunStatus::Crashed;  ///< crashed or timeout (status.hpp)
  int signal = 0;       ///< the signal that ended the child (SIGKILL for a timeout), 0 if it exited
  std::string plugin;   ///< the plugin running when it ended ("torsion plugin 'x'"), "" if none
  std::string message;  ///< one line for the study file's status_message
  double seconds = 0;   ///< how long the task ran
};

class ProcessPool {
 public:
  /// memory_mb ≤ 0 or timeout_s ≤ 0: no such limit. `stop`: no new task once
  /// set. `abandon`: once set, the tasks in flight are given up (their
  /// children killed, neither done nor failed) and run() returns within
  /// ~200 ms, whatever the children are doing.
  ProcessPool(int jobs, double memory_mb, double timeout_s, std::size_t tasks,
              const std::atomic<bool>* stop, const std::atomic<bool>* abandon = nullptr);
  ~ProcessPool();  ///< kills and reaps every child still alive
  ProcessPool(const ProcessPool&) = delete;
  ProcessPool& operator=(const ProcessPool&) = delete;

  /// In the child: task → reply bytes; `warning` a note for the parent. An
  /// exception ends the study (after the tasks in flight) with its message.
  using Work = std::function<std::string(std::size_t task, std::string& warning)>;
  /// In the parent: a reply.
  using Done =
      std::function<void(std::size_t task, const std::string& bytes, const std::string& warning)>;
  /// In the parent: a task whose child died or ran out of time.
  using Failed = std::function<void(std::size_t task, const Fault& fault)>;

  /// Runs tasks 0..tasks−1 (until `stop`), calling done/failed on this thread
  /// as they end. Throws Error if a child's work threw, or a fork failed.
  void run(const Work& work, const Done& done, const Failed& failed);

 private:
  struct Impl;
  Impl* impl_;
};

/// "SIGSEGV" for 11, "signal 64" when it has no name.
std::string signal_name(int sig);

}  // namespace torsim::study_detail
