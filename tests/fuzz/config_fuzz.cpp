// The config loader on arbitrary bytes: a config file (its base: chain, its
// plugin choices and parameters validated against the real plugins) either
// loads or is refused with a torsim::Error. What loads, written back with
// to_yaml(), loads again to the same text (the resolved config round-trips).
#include <cstdint>

#include "fuzz_util.hpp"
#include "torsim/config.hpp"
#include "torsim/error.hpp"
#include "torsim/registry.hpp"

namespace {
const torsim::Registry* g_registry = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_registry = new torsim::Registry();  // the build's plugins (next to the core library)
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file = torsim::fuzz::put("config.yaml", data, size);
  torsim::RunConfig c;
  try {
    c = torsim::load_config(file, {}, *g_registry);
  } catch (const torsim::Error&) {
    return 0;  // refused, with a message: the expected answer to most inputs
  }
  const std::string text = torsim::to_yaml(c);
  try {
    const torsim::RunConfig again = torsim::load_config_text(text, "resolved", {}, *g_registry);
    if (torsim::to_yaml(again) != text)
      torsim::fuzz::violated("the resolved config does not round-trip:\n" + text);
  } catch (const torsim::Error& e) {
    torsim::fuzz::violated(std::string("the resolved config does not load again: ") + e.what() +
                           "\n" + text);
  }
  return 0;
}
