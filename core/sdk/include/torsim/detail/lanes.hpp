// Lane arithmetic for the hand's right-hand side (an implementation detail of
// the SDK and the engine; no stability promise to plugins).
//
// Pair is two doubles in one SSE2 register (a GCC vector extension, also
// clang's): +, −, × and ÷ act lane by lane with the same IEEE rounding as the
// scalar operations, so an expression written once over T ∈ {double, Pair}
// gives, in each lane of the Pair instantiation, the bits of the double one.
// The two fingers' kinematics (finger_kinematics_both) and contacts
// (contact_geometry_both) are evaluated side by side this way, the two
// contacts' rows of the constraint solve likewise (hand_system.cpp).
//
// V3<T> spells out each operation's order, which is the order Eigen's
// fixed-size expressions use (a dot product (a₀b₀ + a₁b₁) + a₂b₂, a product
// Mᵀc term by term in increasing row of M, a cross product
// (a₁b₂ − a₂b₁, a₂b₀ − a₀b₂, a₀b₁ − a₁b₀)). tests/model/lanes_test.cpp checks
// every lane and both builds against the Eigen forms, bit for bit.
#pragma once

#include <cmath>
#include <type_traits>

/// On a function: compiled for AVX, called only where the CPU has it
/// (has_avx()). AVX's three-operand VEX forms of the same SSE2 operations
/// spare the register copies and spills two-operand SSE2 needs (~20 % of a
/// contact_geometry_both call's instructions): target "avx" enables no fused
/// multiply-add, so nothing is contracted, every operation rounds as in the
/// baseline x86-64 code, and the results are the same bits
/// (lanes_test: Lanes.*AvxBuildGivesTheReferenceBits). Eigen's own
/// packets stay SSE2 (its choice follows the translation unit's flags).
#if defined(__GNUC__) && defined(__x86_64__)
#define TORSIM_AVX_TARGET __attribute__((target("avx")))
#else
#define TORSIM_AVX_TARGET
#endif

/// TORSIM_LANES_DISPATCH(name, avx, baseline, (parameters), (arguments))
/// defines name as the choice between the functions avx and baseline (of
/// internal linkage: the resolver takes their addresses PC-relative, with no
/// relocation of its own library that may not be done yet when it runs). An
/// ifunc where the toolchain has them: the loader runs the resolver once, when
/// it binds the symbol, and calls then go straight to the chosen build. Else a
/// call of the baseline: under a sanitizer (a resolver runs before the
/// sanitizer's runtime is set up) and with clang (the sanitizer builds'
/// compiler). It also defines detail::name_baseline and detail::name_avx,
/// each build by itself, for the test that they agree bit for bit
/// (lanes_test; call _avx only where the CPU has AVX).
#define TORSIM_LANES_BUILDS(name, avx, baseline, params, args) \
  namespace detail {                                           \
  void name##_baseline params {                                \
    baseline args;                                             \
  }                                                            \
  void name##_avx params {                                     \
    avx args;                                                  \
  }                                                            \
  }
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__ELF__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define TORSIM_LANES_DISPATCH(name, avx, baseline, params, args)  \
  TORSIM_LANES_BUILDS(name, avx, baseline, params, args)          \
  extern "C" {                                                    \
  static decltype(&name) torsim_resolve_##name() {                \
    __builtin_cpu_init(); /* resolvers run before constructors */ \
    return ::torsim::lanes::has_avx() ? avx : baseline;           \
  }                                                               \
  }                                                               \
  void name params __attribute__((ifunc("torsim_resolve_" #name)));
#else
#define TORSIM_LANES_DISPATCH(name, avx, baseline, params, args) \
  TORSIM_LANES_BUILDS(name, avx, baseline, params, args)         \
  void name params {                                             \
    baseline args;                                               \
  }
#endif

namespace torsim::lanes {

/// Whether this CPU runs AVX code (and the OS saves its registers).
inline bool has_avx() {
#if defined(__GNUC__) && defined(__x86_64__)
  return __builtin_cpu_supports("avx");
#else
  return false;
#endif
}

using Pair = double __attribute__((vector_size(16)));

[[gnu::always_inline]] inline Pair load_pair(const double* p) {
  Pair r;
  __builtin_memcpy(&r, p, sizeof r);
  return r;
}

/// Lane L of t (of a double, the value itself: the scalar instantiation).
template <int L>
[[gnu::always_inline]] inline double lane(const Pair& t) {
  return t[L];
}
template <int L>
[[gnu::always_inline]] inline double lane(const double& t) {
  static_assert(L == 0);
  return t;
}

template <class T>
struct V3 {
  T x, y, z;
};

template <class T>
[[gnu::always_inline]] inline V3<T> operator+(const V3<T>& a, const V3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
[[gnu::always_inline]] inline V3<T> operator-(const V3<T>& a, const V3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
[[gnu::always_inline]] inline V3<T> operator-(const V3<T>& a) {
  return {-a.x, -a.y, -a.z};
}
/// s v (s a lane value or a double, the same in both lanes).
template <class T, class S>
[[gnu::always_inline]] inline V3<T> operator*(const S& s, const V3<T>& v) {
  return {s * v.x, s * v.y, s * v.z};
}
template <class T>
[[gnu::always_inline]] inline T dot(const V3<T>& a, const V3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
[[gnu::always_inline]] inline V3<T> cross(const V3<T>& a, const V3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// A 3×3 matrix by its columns.
template <class T>
struct M3 {
  V3<T> col[3];
};
/// Mᵀ c: entry k is column k of M dotted with c.
template <class T>
[[gnu::always_inline]] inline V3<T> transpose_times(const M3<T>& m, const V3<T>& c) {
  return {dot(m.col[0], c), dot(m.col[1], c), dot(m.col[2], c)};
}
/// (s M)ᵀ c: s multiplies each entry of M before its product with c (as Eigen
/// evaluates (s Mᵀ) c).
template <class T>
[[gnu::always_inline]] inline V3<T> scaled_transpose_times(const T& s, const M3<T>& m,
                                                           const V3<T>& c) {
  return {dot(s * m.col[0], c), dot(s * m.col[1], c), dot(s * m.col[2], c)};
}

/// Whether the n entries at p are all finite (none infinite or NaN), from
/// the exponent bits: they are all ones (inf, NaN) iff adding 2⁵² to them
/// carries into the sign bit. Integer and/add/or only, so the loop
/// vectorizes (three operations per two entries); Eigen's allFinite is a
/// compare and a branch per entry.
inline bool all_finite(const double* p, long n) {
  constexpr unsigned long long kExponent = 0x7ff0000000000000ULL, kOne = 0x0010000000000000ULL;
  unsigned long long carry = 0;
  for (long i = 0; i < n; ++i) {
    unsigned long long bits;
    __builtin_memcpy(&bits, p + i, sizeof bits);
    carry |= (bits & kExponent) + kOne;
  }
  return (carry >> 63) == 0;
}

/// The same in the AVX build (AVX has no 256-bit integer operations): the
/// sum of p_i · 0, each term ±0 for a finite entry and NaN for an infinite
/// or NaN one, is 0 iff all are finite; eight entries a pass in two sums of
/// four lanes (a multiply and an add per four entries). Call only where the
/// CPU has AVX (has_avx()).
TORSIM_AVX_TARGET inline bool all_finite_avx(const double* p, long n) {
  using Lanes4 = double __attribute__((vector_size(32)));
  Lanes4 a = {0, 0, 0, 0}, b = {0, 0, 0, 0};
  long i = 0;
  for (; i + 8 <= n; i += 8) {
    Lanes4 x, y;
    __builtin_memcpy(&x, p + i, sizeof x);
    __builtin_memcpy(&y, p + i + 4, sizeof y);
    a += x * 0.0;
    b += y * 0.0;
  }
  a += b;
  double sum = (a[0] + a[1]) + (a[2] + a[3]);
  for (; i < n; ++i) sum += p[i] * 0.0;
  return sum == 0;
}

}  // namespace torsim::lanes
