// The rolling constraint solve (Eq. (4) with velocity-level stabilization,
// d/dt(A v) = −γ A v): the accelerations and λ from the generalized forces
// (hand_eval.hpp, constrained_acceleration).
#include <cmath>

#include "hand_eval.hpp"
#include "torsim/detail/avx_clones.hpp"

namespace torsim::model_detail {
namespace {

/// Solves S x = b for a symmetric positive definite 4×4 S (Cholesky, unrolled).
[[gnu::always_inline]] inline Eigen::Vector4d solve_spd4(const Eigen::Matrix4d& S,
                                                         const Eigen::Vector4d& b) {
  double L[4][4] = {};
  for (int j = 0; j < 4; ++j) {
    double d = S(j, j);
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    L[j][j] = std::sqrt(d);
    const double inv = 1.0 / L[j][j];
    for (int i = j + 1; i < 4; ++i) {
      double v = S(i, j);
      for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k];
      L[i][j] = v * inv;
    }
  }
  double y[4];
  for (int i = 0; i < 4; ++i) {
    double v = b(i);
    for (int k = 0; k < i; ++k) v -= L[i][k] * y[k];
    y[i] = v / L[i][i];
  }
  Eigen::Vector4d x;
  for (int i = 3; i >= 0; --i) {
    double v = y[i];
    for (int k = i + 1; k < 4; ++k) v -= L[k][i] * x(k);
    x(i) = v / L[i][i];
  }
  return x;
}

/// Rows 2i and 2i + 1 of A (contact i) share their zero columns and sit next
/// to each other in A's column-major storage, so their sums are formed side by
/// side in the two lanes of a Pair: two doubles in one SSE2 register (a GCC
/// vector extension, also clang's), +, − and × lane by lane with the scalar
/// operations' IEEE rounding, each lane term by term as the scalar sum.
using Pair = double __attribute__((vector_size(16)));
[[gnu::always_inline]] inline Pair load_pair(const double* p) {
  Pair r;
  __builtin_memcpy(&r, p, sizeof r);
  return r;
}

/// Rows 2F, 2F + 1 of A times a 12-vector c (c(k) its entry k): finger F's
/// columns, then the object's (Full), or the object's only.
template <int F, bool Full, class C>
[[gnu::always_inline]] inline Pair rows_dot(const Eigen::Matrix<double, 4, 12>& A, C c) {
  const double* a = A.data() + 2 * F;  // A(2F, k) at a[4k], A(2F + 1, k) at a[4k + 1]
  constexpr int j = 3 * F;
  Pair sum;
  if constexpr (Full) {
    sum = load_pair(a + 4 * j) * c(j) + load_pair(a + 4 * (j + 1)) * c(j + 1) +
          load_pair(a + 4 * (j + 2)) * c(j + 2);
    for (int k = 6; k < 12; ++k) sum += load_pair(a + 4 * k) * c(k);
  } else {
    sum = load_pair(a + 24) * c(6);
    for (int k = 7; k < 12; ++k) sum += load_pair(a + 4 * k) * c(k);
  }
  return sum;
}

/// Columns 2F, 2F + 1 of M⁻¹Aᵀ, row k in m[k] (zero in the other finger's rows).
template <int F>
[[gnu::always_inline]] inline void mi_at_columns(const InverseMass& Minv,
                                                 const Eigen::Matrix<double, 4, 12>& A,
                                                 Pair (&m)[12]) {
  const double* a = A.data() + 2 * F;
  constexpr int j = 3 * F, o = 3 * (1 - F);
  const Mat3& M = Minv.finger[F];
  const Pair a0 = load_pair(a + 4 * j), a1 = load_pair(a + 4 * (j + 1)), a2 = load_pair(a + 4 * (j + 2));
  for (int k = 0; k < 3; ++k) {
    m[j + k] = M(k, 0) * a0 + M(k, 1) * a1 + M(k, 2) * a2;
    m[o + k] = Pair{0, 0};
  }
  for (int k = 6; k < 9; ++k) m[k] = Minv.inv_mass * load_pair(a + 4 * k);
  const Pair a9 = load_pair(a + 36), a10 = load_pair(a + 40), a11 = load_pair(a + 44);
  for (int k = 0; k < 3; ++k) m[9 + k] = Minv.rot(k, 0) * a9 + Minv.rot(k, 1) * a10 + Minv.rot(k, 2) * a11;
}

/// The solve of constrained_acceleration (hand_eval.hpp).
///
/// A's rows 2i, 2i + 1 (contact i) are zero in the other finger's three joint
/// columns, and M⁻¹ is block diagonal, so M⁻¹Aᵀ is zero in finger i's rows
/// for the other contact's columns. Each product below is the sum Eigen's
/// fixed-size products form (term by term in increasing column index; a
/// product with such a zero adds ±0 to a partial sum, which leaves it
/// unchanged), with those terms left out: the same values, about a third
/// fewer operations.
[[gnu::always_inline]] inline void solve_constraints(const InverseMass& Minv,
                                                     const Eigen::Matrix<double, 4, 12>& A,
                                                     const Eigen::Vector4d& bias, const Vec12& Q,
                                                     const Vec12& v, double gamma, Vec12& vdot,
                                                     Eigen::Vector4d& lambda, Eigen::Vector4d& Av) {
  Pair m01[12], m23[12];  // M⁻¹Aᵀ: row k, columns (0, 1) and (2, 3)
  mi_at_columns<0>(Minv, A, m01);
  mi_at_columns<1>(Minv, A, m23);
  const Vec12 MiQ = Minv.apply<1>(Q);
  // S = A M⁻¹ Aᵀ: within a contact finger and object terms, across the two
  // contacts the object's only. Column c of M⁻¹Aᵀ is lane c % 2 of its pair.
  Eigen::Matrix4d S;
  double* sp = S.data();  // column c at sp + 4c
  for (int c = 0; c < 4; ++c) {
    const Pair(&m)[12] = c < 2 ? m01 : m23;
    const int lane = c % 2;
    auto col = [&m, lane](int k) { return m[k][lane]; };
    const Pair top = c < 2 ? rows_dot<0, true>(A, col) : rows_dot<0, false>(A, col);
    const Pair bottom = c < 2 ? rows_dot<1, false>(A, col) : rows_dot<1, true>(A, col);
    __builtin_memcpy(sp + 4 * c, &top, sizeof top);
    __builtin_memcpy(sp + 4 * c + 2, &bottom, sizeof bottom);
  }
  auto of = [](const Vec12& x) { return [&x](int k) { return x(k); }; };
  const Pair q01 = rows_dot<0, true>(A, of(MiQ)), q23 = rows_dot<1, true>(A, of(MiQ));
  const Pair v01 = rows_dot<0, true>(A, of(v)), v23 = rows_dot<1, true>(A, of(v));
  const Eigen::Vector4d AMiQ(q01[0], q01[1], q23[0], q23[1]);
  Av = Eigen::Vector4d(v01[0], v01[1], v23[0], v23[1]);
  lambda = solve_spd4(S, AMiQ + bias + gamma * Av);
  // v̇ = M⁻¹Q − (M⁻¹Aᵀ) λ: finger f's joints see its own contact's λ only.
  const double l0 = lambda(0), l1 = lambda(1), l2 = lambda(2), l3 = lambda(3);
  for (int k = 0; k < 3; ++k) vdot(k) = MiQ(k) - (m01[k][0] * l0 + m01[k][1] * l1);
  for (int k = 3; k < 6; ++k) vdot(k) = MiQ(k) - (m23[k][0] * l2 + m23[k][1] * l3);
  for (int k = 6; k < 12; ++k)
    vdot(k) = MiQ(k) - (m01[k][0] * l0 + m01[k][1] * l1 + m23[k][0] * l2 + m23[k][1] * l3);
}

}  // namespace

static void invert_finger_inertia(const Mat3& H, Mat3& inv) {
  // H = blockdiag(planar 2×2, H33).
  const double det = H(0, 0) * H(1, 1) - H(0, 1) * H(1, 0);
  inv.setZero();
  inv(0, 0) = H(1, 1) / det;
  inv(0, 1) = -H(0, 1) / det;
  inv(1, 0) = -H(1, 0) / det;
  inv(1, 1) = H(0, 0) / det;
  inv(2, 2) = 1.0 / H(2, 2);
}

InverseMass InverseMass::of(const std::array<FingerKinematics, kFingers>& fk, double inv_mass,
                            double inv_ibar) {
  InverseMass Minv;
  for (int i = 0; i < kFingers; ++i) invert_finger_inertia(fk[i].H, Minv.finger[i]);
  Minv.inv_mass = inv_mass;
  Minv.rot << inv_ibar, 0.0, 0.0, 0.0, inv_ibar, 0.0, 0.0, 0.0, inv_ibar;  // Ī⁻¹ = I₃ / ibar
  return Minv;
}

/// In a function of its own (the caller's inlining budget is not spent
/// here), in the AVX clone where the CPU has it.
TORSIM_AVX_CLONES void constrained_acceleration(const InverseMass& Minv,
                                                const Eigen::Matrix<double, 4, 12>& A,
                                                const Eigen::Vector4d& bias, const Vec12& Q,
                                                const Vec12& v, double gamma, Vec12& vdot,
                                                Eigen::Vector4d& lambda, Eigen::Vector4d& Av) {
  solve_constraints(Minv, A, bias, Q, v, gamma, vdot, lambda, Av);
}

}  // namespace torsim::model_detail
