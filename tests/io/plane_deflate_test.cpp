// The study file's level-1 encoder (core/io/plane_deflate.hpp): every stream
// it writes is a valid zlib stream that inflates to the input, whatever the
// input; on the study's own float series it is as small as zlib's level 1.
#include "plane_deflate.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "run_record.hpp"
#include "study_file.hpp"

namespace {

using torsim::study_detail::deflate_planes;
using Bytes = std::vector<unsigned char>;

/// Inflates with zlib (the same inflate HDF5's deflate filter calls) and
/// checks the output is `in`, byte for byte; returns the stream's size.
std::size_t round_trip(const Bytes& in, std::size_t planes, std::size_t period = 1) {
  const std::string z = deflate_planes(in.data(), in.size(), planes, period);
  EXPECT_GE(z.size(), 6u);
  Bytes back(in.size() + 16);
  uLongf n = static_cast<uLongf>(back.size());
  const int rc = uncompress(back.data(), &n, reinterpret_cast<const Bytef*>(z.data()),
                            static_cast<uLong>(z.size()));
  EXPECT_EQ(rc, Z_OK) << "inflate rejected the stream of " << in.size() << " bytes in " << planes
                      << " planes (period " << period << ")";
  EXPECT_EQ(n, in.size());
  back.resize(n);
  EXPECT_TRUE(back == in) << "the stream inflates to other bytes";
  return z.size();
}

/// The same bytes through zlib's own level 1 (compress2): the size to match.
std::size_t zlib_level_1(const std::string& raw) {
  uLongf n = compressBound(static_cast<uLong>(raw.size()));
  std::string out(n, '\0');
  EXPECT_EQ(compress2(reinterpret_cast<Bytef*>(out.data()), &n,
                      reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()), 1),
            Z_OK);
  return n;
}

TEST(PlaneDeflate, EmptyAndTinyInputsAreValidStreams) {
  round_trip({}, 1);
  round_trip({}, 4);
  for (std::size_t n = 1; n <= 40; ++n) {
    Bytes b(n);
    for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<unsigned char>(i * 37 % 5);
    round_trip(b, 1);
    if (n % 4 == 0) round_trip(b, 4, 3);
  }
}

TEST(PlaneDeflate, RandomBytesAreStoredAndStayWithinTheirBound) {
  std::mt19937 gen(7);
  for (std::size_t n : {100u, 4004u, 65535u, 65536u, 200003u}) {
    Bytes b(n);
    for (auto& c : b) c = static_cast<unsigned char>(gen());
    const std::size_t z = round_trip(b, 1);
    // Stored blocks: 5 bytes each per 65,535, the header, the end and Adler-32.
    EXPECT_LE(z, n + 5 * (n / 65535 + 1) + 16) << n << " random bytes";
  }
}

TEST(PlaneDeflate, ConstantAndRunHeavyPlanesShrinkToAFewBytesPerRun) {
  Bytes zeros(100000, 0);
  EXPECT_LT(round_trip(zeros, 1), 1000u) << "100,000 equal bytes";
  Bytes runs;
  std::mt19937 gen(3);
  while (runs.size() < 50000) runs.insert(runs.end(), 3 + gen() % 600, static_cast<unsigned char>(gen()));
  const std::size_t z = round_trip(runs, 1);
  EXPECT_LT(z, runs.size() / 20) << "runs of 3 to 600 equal bytes";
}

TEST(PlaneDeflate, ThePeriodMatchesTheSameByteOfThePreviousSample) {
  // A multi-component variable's plane: component c of sample t at t·R + c,
  // each component constant: no byte equals its neighbour, every byte the
  // one R back.
  for (std::size_t R : {2u, 3u, 4u, 5u, 8u, 12u, 13u, 100u}) {
    Bytes b;
    for (std::size_t t = 0; t < 3000; ++t)
      for (std::size_t c = 0; c < R; ++c) b.push_back(static_cast<unsigned char>(17 * c + 1));
    const std::size_t with = round_trip(b, 1, R);
    EXPECT_LT(with, b.size() / 30) << "period " << R;
    round_trip(b, 1, 1);  // the wrong period: still valid
  }
}

TEST(PlaneDeflate, SkewedFrequenciesNeedingCodesLongerThan15BitsAreLimited) {
  // Fibonacci frequencies make a Huffman tree 25 levels deep; deflate allows
  // 15. The bytes come in random order (the runs among them become matches).
  std::vector<std::size_t> f = {1, 1};
  while (f.size() < 25) f.push_back(f[f.size() - 1] + f[f.size() - 2]);
  Bytes b;
  std::vector<std::size_t> left = f;
  std::mt19937 gen(11);
  const std::size_t total = std::accumulate(f.begin(), f.end(), std::size_t{0});
  while (b.size() < total) {
    const auto s = static_cast<std::size_t>(gen() % f.size());
    if (left[s] == 0) continue;
    --left[s];
    b.push_back(static_cast<unsigned char>(s * 10));
  }
  const std::size_t z = round_trip(b, 1);
  EXPECT_LT(z, b.size() / 2) << "a skewed alphabet of 25 symbols codes in well under 4 bits";
}

TEST(PlaneDeflate, EachPlaneGetsItsOwnCode) {
  // Plane 0 random, plane 1 two symbols in random order, plane 2 constant:
  // the block per plane stores the first, codes the second in about a bit a
  // byte (its runs of 4 or more as matches cost a little more) and the third
  // in almost nothing. One code for all three (zlib's single block) cannot
  // give the second plane's symbols less than ~2 bits.
  const std::size_t m = 20000;
  Bytes b(3 * m);
  std::mt19937 gen(5);
  for (std::size_t i = 0; i < m; ++i) {
    b[i] = static_cast<unsigned char>(gen());
    b[m + i] = static_cast<unsigned char>(gen() % 2 ? 'a' : 'b');
    b[2 * m + i] = 9;
  }
  const std::size_t z = round_trip(b, 3);
  EXPECT_LT(z, m + 3 * m / 16 + m / 100) << "stored + 1.5 bits a byte + runs";
  const std::size_t zl = zlib_level_1(std::string(b.begin(), b.end()));
  EXPECT_LT(z + m / 10, zl) << z << " bytes against zlib's single block's " << zl;
}

TEST(PlaneDeflate, RejectsBytesThatAreNotWholePlanes) {
  const Bytes b(10, 1);
  EXPECT_THROW(deflate_planes(b.data(), b.size(), 3), std::invalid_argument);
  EXPECT_THROW(deflate_planes(b.data(), b.size(), 0), std::invalid_argument);
}

// The study's own rows: smooth float series (here a damped oscillation and
// a slow ramp in 1, 3 and 4 components), as encode_chunk stores them at
// level 1. They inflate to the float32 values, and the stream is within 3 %
// of zlib's level 1 on the same shuffled bytes.
TEST(PlaneDeflate, StudyRowsInflateToTheirFloatsAsSmallAsZlibsLevelOne) {
  for (std::size_t row : {1u, 3u, 4u}) {
    torsim::RunVariable v;
    v.name = "x";
    v.shape = {1001, row};
    for (std::size_t t = 0; t < 1001; ++t)
      for (std::size_t c = 0; c < row; ++c)
        v.data.push_back(c == 1 ? 0.05 + 1e-4 * static_cast<double>(t)
                                : std::exp(-0.003 * static_cast<double>(t)) *
                                      std::sin(0.02 * static_cast<double>(t) + static_cast<double>(c)));
    const std::string z = torsim::study_detail::encode_chunk(v, 1001, true, 1);
    const std::string raw = torsim::study_detail::encode_chunk(v, 1001, true, 0);
    std::string shuffled(raw.size(), '\0');
    const std::size_t count = raw.size() / 4;
    for (std::size_t i = 0; i < count; ++i)
      for (std::size_t j = 0; j < 4; ++j) shuffled[j * count + i] = raw[i * 4 + j];
    Bytes back(shuffled.size());
    uLongf n = static_cast<uLongf>(back.size());
    ASSERT_EQ(uncompress(back.data(), &n, reinterpret_cast<const Bytef*>(z.data()),
                         static_cast<uLong>(z.size())),
              Z_OK);
    ASSERT_EQ(n, shuffled.size());
    EXPECT_EQ(std::string(back.begin(), back.end()), shuffled) << row << " components";
    const std::size_t zl = zlib_level_1(shuffled);
    EXPECT_LE(static_cast<double>(z.size()), 1.03 * static_cast<double>(zl))
        << row << " components: " << z.size() << " bytes against zlib's " << zl;
  }
}

}  // namespace
