// The CPU time of the calling thread: what a thread's own work costs, not
// the time it waited for a core (a study's HDF5 share, `torsim run
// --timings`' per-thread figures).
#pragma once

#include <time.h>

namespace torsim {

/// CPU time of the calling thread [s] (CLOCK_THREAD_CPUTIME_ID).
inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace torsim
