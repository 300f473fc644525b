// A fast deflate encoder for byte-shuffled numbers: the study file's level-1
// chunks.
//
// What it writes: a zlib stream (RFC 1950: header 78 01, deflate blocks,
// Adler-32 of the input) that any inflate reads, so HDF5's own deflate filter
// (h5py, MATLAB, netCDF, h5dump) decodes the chunk as it decodes zlib's.
//
// How. HDF5's shuffle filter lays a chunk of n k-byte numbers out as k byte
// planes of n bytes (byte j of number i at j·n + i). The planes differ
// wildly: on the study's float32 time series zlib's level 1 reaches ratios
// of 0.97, 0.87, 0.42 and 0.04 from the lowest mantissa byte to the
// exponent. This encoder gives each plane its own deflate block (RFC 1951
// §3.2): a dynamic-Huffman block whose codes are that plane's alone, with a
// byte's repetitions as matches at distance 1 (runs; no other string
// matching), or a stored block where that is no longer (the near-random
// low mantissa bytes). Huffman codes are built by Moffat & Katajainen's
// in-place algorithm (WADS 1995) and limited to 15 bits (7 for the
// code-length code) by moving leaves down (as zlib and miniz do).
//
// Why: zlib's level 1 spends most of its time Huffman-coding the
// near-random planes through its general string matcher; here a plane costs
// two linear passes and one code construction (BM_EncodeStudyRow: 3.1× zlib's
// level 1 on a study run's rows, at the same size). The output is a valid
// stream for every input (tests/io/plane_deflate_test.cpp: round trips
// through zlib's inflate on random, constant, run-heavy, periodic, skewed
// and empty inputs; tests/fuzz/deflate_fuzz.cpp on any bytes).
#pragma once

#include <cstddef>
#include <string>

namespace torsim::study_detail {

/// The zlib stream of data[0, n), read as `planes` consecutive byte planes
/// of n / planes bytes each (n a multiple of planes; planes ≥ 1), one deflate
/// block (dynamic Huffman with runs, or stored) per plane.
std::string deflate_planes(const unsigned char* data, std::size_t n, std::size_t planes,
                           std::size_t period = 1);

}  // namespace torsim::study_detail
