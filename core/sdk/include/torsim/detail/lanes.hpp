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
// every lane against the Eigen forms, bit for bit.
#pragma once

#include <cmath>
#include <type_traits>

/// On the right-hand side's three arithmetic kernels (both fingers'
/// kinematics, both contacts' geometry, the rolling constraint solve): GCC
/// compiles each twice, for the baseline x86-64 and for AVX, and the loader
/// picks the AVX clone where the CPU has it (an ifunc the compiler writes).
/// AVX's three-operand forms of the same SSE2 operations spare register
/// copies; target "avx" enables no fused multiply-add, so every operation
/// rounds as in the baseline and the bits are the same (lanes_test compares
/// the clones this CPU runs with plain Eigen forms compiled for the baseline;
/// what it earns: docs/benchmarks.md). Not under clang or a sanitizer (whose runtime is not
/// set up when an ifunc resolver runs).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__ELF__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define TORSIM_AVX_CLONES __attribute__((target_clones("avx", "default")))
#else
#define TORSIM_AVX_CLONES
#endif

namespace torsim::lanes {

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

}  // namespace torsim::lanes
