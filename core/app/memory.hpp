// The torsim process's allocator tuning (a front end's choice, not the engine's).
#pragma once

#include <malloc.h>

namespace torsim::app {

/// For a process that does many runs (studies, benchmarks): makes glibc keep
/// freed run buffers (a 10 s run at 1 ms holds ~7 MB of samples) in its heap
/// for the next run instead of unmapping them, so the next run does not pay
/// first-touch page faults again (~6 ms per paper run on the project's VM).
/// Sets M_MMAP_THRESHOLD to 32 MiB and M_TRIM_THRESHOLD to 256 MiB.
inline void retain_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

}  // namespace torsim::app
