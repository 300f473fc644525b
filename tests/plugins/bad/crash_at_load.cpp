// A library whose static initializer dereferences a null pointer: loading it
// kills the process that loads it (discovery must survive it).
#include <cstdint>

#include "bad_plugins.hpp"
#include "torsim/plugin.hpp"

namespace {
struct CrashOnLoad {
  CrashOnLoad() {
    static volatile std::uintptr_t nowhere = 0;  // (not a constant: the store stays)
    *reinterpret_cast<volatile int*>(nowhere) = 1;  // SIGSEGV at dlopen
  }
} crash_on_load;
}  // namespace

TORSIM_PLUGIN(torsim::test_plugins::Quiet, torsim::PluginKind::Torsion, "crash-at-load", "1.0.0",
              "crashes while it is loaded")
