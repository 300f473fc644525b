// The file commands' heap on transparent huge pages (core/app/memory.hpp):
// what the process allocates after heap_on_huge_pages() starts on a 2 MiB
// boundary, in a range advised MADV_HUGEPAGE, and is faulted as huge pages.
// Each case runs in its own process (gtest_discover_tests), as main() calls
// it once at the start.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "memory.hpp"

namespace {

constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;

std::string read(const char* path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The kernel offers THP on request: enabled is [madvise] or [always].
bool thp_on_request() {
  const std::string e = read("/sys/kernel/mm/transparent_hugepage/enabled");
  return e.find("[madvise]") != std::string::npos || e.find("[always]") != std::string::npos;
}

/// A field (kB) of the /proc/self/smaps entry holding address a.
long smaps_field(std::uintptr_t a, const std::string& field) {
  std::ifstream in("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    std::uintptr_t lo = 0, hi = 0;
    if (std::sscanf(line.c_str(), "%lx-%lx ", &lo, &hi) == 2) {  // a mapping's first line
      inside = lo <= a && a < hi;
      continue;
    }
    if (inside && line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
  }
  return -1;
}

/// The name at the end of the /proc/self/maps line of the mapping holding a
/// ("[heap]" for the program's break heap; "" for an anonymous mapping).
std::string mapping_name(std::uintptr_t a) {
  std::ifstream in("/proc/self/maps");
  std::string line;
  while (std::getline(in, line)) {
    std::uintptr_t lo = 0, hi = 0;
    if (std::sscanf(line.c_str(), "%lx-%lx ", &lo, &hi) != 2 || a < lo || a >= hi) continue;
    std::istringstream fields(line);
    std::string address, permissions, offset, device, inode, name;
    fields >> address >> permissions >> offset >> device >> inode >> name;
    return name;
  }
  return "(unmapped)";
}

long vmstat(const std::string& key) {
  std::ifstream in("/proc/vmstat");
  std::string k;
  long v = 0;
  while (in >> k >> v)
    if (k == key) return v;
  return -1;
}

TEST(HeapOnHugePages, WhatIsAllocatedNextStartsOnA2MiBBoundaryInAnAdvisedRange) {
  if (!torsim::app::kGlibcMalloc) GTEST_SKIP() << "not glibc's malloc (a sanitizer build)";
  if (!thp_on_request()) GTEST_SKIP() << "transparent huge pages are off on this machine";
  torsim::app::retain_freed_memory();
  torsim::app::heap_on_huge_pages();
  // Larger than any chunk the test's start-up freed: it comes from the top.
  constexpr std::size_t kSize = std::size_t{1} << 20;
  void* p = std::malloc(kSize);
  ASSERT_NE(p, nullptr);
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  EXPECT_EQ(a % kHuge, 0u) << "expected the allocation on a 2 MiB boundary; it is " << a % kHuge
                           << " bytes past one";
  EXPECT_EQ(smaps_field(a, "THPeligible"), 1) << "the range holding it is not advised MADV_HUGEPAGE";

  // Touched, the first 2 MiB range is one huge page, not 512 small ones
  // (unless the kernel found no free huge page: then it says so in vmstat).
  const long fallback = vmstat("thp_fault_fallback");
  std::memset(p, 1, kSize);
  const long huge_kb = smaps_field(a, "AnonHugePages");
  if (huge_kb < 2048 && vmstat("thp_fault_fallback") > fallback)
    GTEST_SKIP() << "the kernel had no free huge page (thp_fault_fallback rose)";
  EXPECT_GE(huge_kb, 2048) << "expected at least one 2 MiB huge page (2048 kB) in the range";
  std::free(p);
}

// one_arena() (torsim run): a second thread's allocations come from the main
// arena, in the program's heap (on huge pages there), not from an arena of
// that thread's own, mapped apart in 4 KiB pages.
TEST(OneArena, ASecondThreadAllocatesFromTheProgramsHeap) {
  if (!torsim::app::kGlibcMalloc) GTEST_SKIP() << "not glibc's malloc (a sanitizer build)";
  torsim::app::one_arena();
  std::uintptr_t a = 0;
  std::thread([&a] {
    void* p = std::malloc(4096);
    a = reinterpret_cast<std::uintptr_t>(p);
    std::free(p);
  }).join();
  EXPECT_EQ(mapping_name(a), "[heap]") << "expected the second thread's allocation in the program's "
                                          "heap; it is in another mapping";
}

}  // namespace
