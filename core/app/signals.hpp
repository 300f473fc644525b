// Ctrl-C and SIGTERM for a front end (the CLI, the Python module): while a
// StopOnSignals lives, SIGINT and SIGTERM set its flag (a study stops after
// the runs in progress: StudyOptions::stop), and a second one its abandon
// flag (the runs in flight are given up: StudyOptions::abandon); the
// handlers before it come back as they were, flags included (an embedding
// interpreter's, e.g. Python's, which must not become SA_RESTART).
#pragma once

#include <atomic>
#include <csignal>

namespace torsim::app {

class StopOnSignals {
 public:
  StopOnSignals() {
    stop_ = false;
    abandon_ = false;
    signal_ = 0;
    struct sigaction a {};
    a.sa_handler = &StopOnSignals::on_signal;
    a.sa_flags = SA_RESTART;  // as std::signal gave: the pool's reads and waits go on
    sigemptyset(&a.sa_mask);
    sigaction(SIGINT, &a, &old_int_);
    sigaction(SIGTERM, &a, &old_term_);
  }
  ~StopOnSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

  std::atomic<bool>* flag() { return &stop_; }
  const std::atomic<bool>* abandon() const { return &abandon_; }
  const std::atomic<int>* signal() const { return &signal_; }

 private:
  static void on_signal(int sig) {
    signal_ = sig;
    if (stop_.exchange(true)) abandon_ = true;  // the second signal
  }
  static inline std::atomic<bool> stop_{false}, abandon_{false};
  static inline std::atomic<int> signal_{0};
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace torsim::app
