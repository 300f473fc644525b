// The torsim process's allocator tuning (a front end's choice, not the engine's).
#pragma once

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

namespace torsim::app {

/// Whether malloc is glibc's: a sanitizer brings its own allocator, whose
/// layout heap_on_huge_pages() knows nothing of (GCC says so with
/// __SANITIZE_*__, clang, which the sanitizer stages use, with __has_feature).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kGlibcMalloc = false;
#elif defined(__has_feature)
inline constexpr bool kGlibcMalloc = !__has_feature(address_sanitizer) &&
                                     !__has_feature(thread_sanitizer) &&
                                     !__has_feature(memory_sanitizer);
#else
inline constexpr bool kGlibcMalloc = true;
#endif

/// For a process that does many runs (studies, benchmarks): makes glibc keep
/// freed run buffers (a 10 s run at 1 ms holds ~7 MB of samples) in its heap
/// for the next run instead of unmapping them, so the next run does not pay
/// first-touch page faults again.
/// Sets M_MMAP_THRESHOLD to 32 MiB and M_TRIM_THRESHOLD to 256 MiB.
inline void retain_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

/// For a process that writes files (run, study): backs the heap with
/// transparent huge pages where the kernel offers them on request
/// (/sys/kernel/mm/transparent_hugepage/enabled = madvise or always). A paper
/// run touches ~10 MB of fresh heap (HDF5 and its libraries, the run's
/// buffers, the block of samples): as 4 KiB pages that is ~600 first-touch
/// page faults, as 2 MiB pages a handful (what it earns: docs/benchmarks.md).
/// The heap is grown now by 64 MiB of address space (nothing is touched) and
/// that range, from a 2 MiB boundary past every page already touched, is
/// advised MADV_HUGEPAGE, as glibc's own glibc.malloc.hugetlb=1 tunable does
/// (which only the environment of a starting process can set). The next
/// allocation starts at that boundary (tests/app/memory_test.cpp checks it).
/// Later growth keeps the 64 MiB step (M_TOP_PAD). Where THP is off, madvise
/// fails and nothing changes; under a sanitizer's allocator nothing is done.
/// Call after retain_freed_memory() (everything below 32 MiB from the heap).
inline void heap_on_huge_pages() {
  if constexpr (!kGlibcMalloc) return;
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  constexpr std::size_t kGrow = std::size_t{1} << 20;
  constexpr std::uintptr_t kHeader = 2 * sizeof(std::size_t);  // malloc's chunk header
  constexpr int kReserve = 64 << 20;
  mallopt(M_TOP_PAD, kReserve);
  // Larger than the initial heap's top: malloc grows the heap by it plus the
  // pad, carved from the start of the top chunk (the untouched rest of the
  // heap), and writes the new top's header just past it, touching that one
  // page; freed, it returns to the top (M_TRIM_THRESHOLD keeps it there).
  void* grow = std::malloc(kGrow);
  asm volatile("" : : "r"(grow) : "memory");  // not elided with the free
  const auto top = reinterpret_cast<std::uintptr_t>(grow);
  std::free(grow);
  // Advised from the first 2 MiB boundary past that touched page: a 2 MiB
  // range with a page already touched is faulted in 4 KiB pages.
  const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const std::uintptr_t from = (top + kGrow + kHeader + kHuge) & ~(kHuge - 1);
  const std::uintptr_t to = end & ~(kHuge - 1);
  if (to <= from || madvise(reinterpret_cast<void*>(from), to - from, MADV_HUGEPAGE) != 0) return;
  // The top chunk starts below `from` (1–3 MiB below, in 4 KiB pages): taken
  // by one allocation never freed or touched (address space only), so that
  // what the process allocates next starts at `from`, on huge pages.
  static void* const below = std::malloc(from - top - kHeader);  // reachable: no leak reported
  asm volatile("" : : "r"(below) : "memory");  // kept: it holds the top at `from`
}

/// For `torsim run`, whose second thread loads HDF5 while the run computes
/// (DeferredRunFile): one malloc arena for all threads, so that the loader's
/// allocations come from the heap on huge pages instead of a thread arena in
/// 4 KiB pages (the loader is the longer of the two threads; what it earns:
/// docs/benchmarks.md). The run's thread does not
/// allocate while it computes, so the two do not contend for the arena.
/// Call before the second thread starts.
inline void one_arena() { mallopt(M_ARENA_MAX, 1); }

}  // namespace torsim::app
