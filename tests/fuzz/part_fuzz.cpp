// The part reader (a study's per-run files, and the worker processes' replies)
// on arbitrary bytes: a part either parses or is refused as damaged with a
// torsim::Error, never read out of bounds; what parses, written again,
// gives the same bytes.
#include <cstdint>

#include "fuzz_util.hpp"
#include "study_file.hpp"
#include "torsim/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  namespace sd = torsim::study_detail;
  try {
    const sd::Record r = sd::parse_part(bytes, "fuzz.part");
    if (sd::part_bytes(r) != bytes) torsim::fuzz::violated("a parsed part does not write back");
  } catch (const torsim::Error&) {
  }
  try {
    double seconds = 0;
    bool cached = false, damaged = false;
    (void)sd::parse_wire(bytes, seconds, cached, damaged);
  } catch (const torsim::Error&) {
  }
  return 0;
}
