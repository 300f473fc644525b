#include "sobol.hpp"

#include <array>
#include <bit>
#include <random>
#include <string>

#include "torsim/error.hpp"

namespace torsim {
namespace {

/// One dimension's primitive polynomial (degree s, middle coefficients a)
/// and initial direction numbers m_1..m_s (Joe & Kuo 2008). Dimension 1 is
/// van der Corput's (all m_k = 1).
struct Direction {
  int s;
  unsigned a;
  std::array<unsigned, 7> m;
};
constexpr std::array<Direction, kSobolMaxDims - 1> kDirections = {{
    {1, 0, {1}},
    {2, 1, {1, 3}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},
    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
    {5, 11, {1, 1, 5, 1, 1}},
    {5, 13, {1, 1, 1, 3, 11}},
    {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}},
    {6, 13, {1, 1, 1, 15, 21, 21}},
    {6, 16, {1, 3, 1, 13, 27, 49}},
    {6, 19, {1, 1, 1, 15, 7, 5}},
    {6, 22, {1, 3, 1, 15, 13, 25}},
    {6, 25, {1, 1, 5, 5, 19, 61}},
    {7, 1, {1, 3, 7, 11, 23, 15, 103}},
    {7, 4, {1, 3, 7, 13, 13, 15, 69}},
}};

constexpr int kBits = 32;

/// Direction numbers V_k = m_k 2^(32−k), k = 1..32, of dimension j (0-based).
std::array<std::uint32_t, kBits> directions(int j) {
  std::array<std::uint32_t, kBits> v{};
  if (j == 0) {
    for (int k = 0; k < kBits; ++k) v[static_cast<std::size_t>(k)] = 1u << (kBits - 1 - k);
    return v;
  }
  const Direction& d = kDirections[static_cast<std::size_t>(j - 1)];
  std::array<std::uint64_t, kBits> m{};
  for (int k = 0; k < d.s; ++k) m[static_cast<std::size_t>(k)] = d.m[static_cast<std::size_t>(k)];
  // m_k = 2 a_1 m_{k−1} ⊕ 2² a_2 m_{k−2} ⊕ … ⊕ 2^(s−1) a_(s−1) m_{k−s+1} ⊕ 2^s m_{k−s} ⊕ m_{k−s}
  for (int k = d.s; k < kBits; ++k) {
    std::uint64_t x = m[static_cast<std::size_t>(k - d.s)];
    x ^= m[static_cast<std::size_t>(k - d.s)] << d.s;
    for (int i = 1; i < d.s; ++i)
      if ((d.a >> (d.s - 1 - i)) & 1u) x ^= m[static_cast<std::size_t>(k - i)] << i;
    m[static_cast<std::size_t>(k)] = x;
  }
  for (int k = 0; k < kBits; ++k)
    v[static_cast<std::size_t>(k)] =
        static_cast<std::uint32_t>(m[static_cast<std::size_t>(k)] << (kBits - 1 - k));
  return v;
}

}  // namespace

std::vector<double> sobol_points(int dims, long n, bool scramble, std::uint64_t seed) {
  if (dims < 1 || dims > kSobolMaxDims)
    throw Error("Sobol points: " + std::to_string(dims) + " dimensions asked for (1 to " +
                std::to_string(kSobolMaxDims) + ")");
  if (n < 0 || n > (1L << 31)) throw Error("Sobol points: at most 2^31 points");
  std::vector<std::array<std::uint32_t, kBits>> v(static_cast<std::size_t>(dims));
  std::vector<std::uint32_t> shift(static_cast<std::size_t>(dims), 0);
  std::mt19937_64 gen(seed);
  for (int j = 0; j < dims; ++j) {
    v[static_cast<std::size_t>(j)] = directions(j);
    if (!scramble) continue;
    // A random lower-triangular binary matrix L with unit diagonal over the
    // digits (digit 1 the most significant bit): V_k ← L V_k; then a shift.
    std::array<std::uint32_t, kBits> rows{};
    for (int i = 0; i < kBits; ++i) {
      const std::uint32_t below = i == 0 ? 0u : static_cast<std::uint32_t>(~0u << (kBits - i));
      rows[static_cast<std::size_t>(i)] =
          (static_cast<std::uint32_t>(gen()) & below) | (1u << (kBits - 1 - i));
    }
    for (std::uint32_t& vk : v[static_cast<std::size_t>(j)]) {
      std::uint32_t out = 0;
      for (int i = 0; i < kBits; ++i)
        if (std::popcount(rows[static_cast<std::size_t>(i)] & vk) & 1) out |= 1u << (kBits - 1 - i);
      vk = out;
    }
    shift[static_cast<std::size_t>(j)] = static_cast<std::uint32_t>(gen());
  }
  std::vector<double> out(static_cast<std::size_t>(n) * static_cast<std::size_t>(dims));
  std::vector<std::uint32_t> x(static_cast<std::size_t>(dims), 0);
  constexpr double scale = 1.0 / 4294967296.0;  // 2^-32
  for (long k = 0; k < n; ++k) {
    if (k > 0) {  // Gray code: flip the direction of the lowest zero bit of k − 1
      const int c = std::countr_one(static_cast<std::uint64_t>(k - 1));
      for (int j = 0; j < dims; ++j)
        x[static_cast<std::size_t>(j)] ^= v[static_cast<std::size_t>(j)][static_cast<std::size_t>(c)];
    }
    for (int j = 0; j < dims; ++j)
      out[static_cast<std::size_t>(k) * static_cast<std::size_t>(dims) + static_cast<std::size_t>(j)] =
          static_cast<double>(x[static_cast<std::size_t>(j)] ^ shift[static_cast<std::size_t>(j)]) * scale;
  }
  return out;
}

}  // namespace torsim
