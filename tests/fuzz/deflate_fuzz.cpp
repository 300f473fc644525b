// The study file's plane encoder (core/io/plane_deflate.hpp) on arbitrary
// bytes, plane counts and periods: its stream always inflates, through
// zlib's inflate (HDF5's deflate filter), to exactly the bytes given.
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_util.hpp"
#include "plane_deflate.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  const std::size_t planes = 1 + data[0] % 8;
  const std::size_t period = 1 + (data[1] | std::size_t{data[2]} << 8) % 300;
  const std::size_t n = (size - 3) / planes * planes;
  const unsigned char* in = data + 3;
  const std::string z = torsim::study_detail::deflate_planes(in, n, planes, period);
  std::vector<unsigned char> back(n + 1);
  uLongf got = static_cast<uLongf>(back.size());
  if (uncompress(back.data(), &got, reinterpret_cast<const Bytef*>(z.data()),
                 static_cast<uLong>(z.size())) != Z_OK)
    torsim::fuzz::violated("inflate rejects the stream");
  if (got != n || (n > 0 && std::memcmp(back.data(), in, n) != 0))
    torsim::fuzz::violated("the stream inflates to other bytes");
  return 0;
}
