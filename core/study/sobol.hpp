// Sobol' low-discrepancy points (Bratley & Fox 1988; direction numbers of
// Joe & Kuo 2008, "new-joe-kuo-6.21201", the first 21 dimensions), optionally
// scrambled by a random linear matrix scramble with a digital shift (Owen's
// LMS, Matoušek 1998), seeded. Unscrambled, the points are those of
// scipy.stats.qmc.Sobol(scramble=False) (tests/python/module: every point of
// all 21 dimensions at 2^12 points). For combine: sobol (Saltelli's scheme).
#pragma once

#include <cstdint>
#include <vector>

#include "torsim/export.hpp"

namespace torsim {

inline constexpr int kSobolMaxDims = 21;

/// n points of `dims` dimensions (row-major: point k's coordinates at
/// [k * dims, (k + 1) * dims)), in [0, 1), the first point of an unscrambled
/// sequence the origin. Throws Error for dims outside [1, kSobolMaxDims] or n
/// above 2^31.
TORSIM_API std::vector<double> sobol_points(int dims, long n, bool scramble, std::uint64_t seed);

}  // namespace torsim
