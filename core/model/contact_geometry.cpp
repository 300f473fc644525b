#include "torsim/contact_geometry.hpp"

#include <type_traits>

#include "torsim/detail/lanes.hpp"

namespace torsim {
namespace {

using lanes::lane;
using lanes::M3;
using lanes::Pair;
using lanes::V3;

/// What contact_geometry computes, lane by lane; the finger's own three
/// joint columns of each row (the other finger's are zero).
template <class T>
struct Geometry {
  T penetration, penetration_rate, rho, Y, Z, bias_y, bias_z;
  V3<T> point;
  V3<T> grad_q, grad_x, grad_theta;  ///< ∂Δr/∂q_i, ∂Δr/∂x, ∂Δr/∂θ
  V3<T> y_q, y_x, y_theta;           ///< the Y row
  V3<T> z_q, z_x, z_theta;           ///< the Z row
};

/// The fingertip's kinematics that the geometry reads.
template <class T>
struct Tip {
  V3<T> tip, tip_velocity, tip_bias, omega, omega_bias;
  M3<T> J0, Jw;
};

/// The object's pose and velocity, the same in every lane.
struct Object {
  V3<double> rX, rY, rZ, x, xd, w;
};

template <class T>
[[gnu::always_inline]] inline V3<T> broadcast(const V3<double>& v) {
  if constexpr (std::is_same_v<T, double>)
    return v;
  else
    return {T{v.x, v.x}, T{v.y, v.y}, T{v.z, v.z}};
}

/// One contact per lane; s is its side s_i (±1). Each expression is the
/// one this function had in Eigen, in the order Eigen evaluates it.
template <class T>
[[gnu::always_inline]] inline Geometry<T> evaluate(const T& s, double tip_radius, double half_width,
                                                   const Object& o, const Tip<T>& fk) {
  using lanes::cross;
  using lanes::dot;
  Geometry<T> g;
  const V3<T> rX = broadcast<T>(o.rX), rY = broadcast<T>(o.rY), rZ = broadcast<T>(o.rZ);
  const V3<T> x = broadcast<T>(o.x), xd = broadcast<T>(o.xd), w = broadcast<T>(o.w);
  const V3<T> dc = x - fk.tip;
  g.penetration = (tip_radius + half_width) + s * dot(rX, dc);  // Eq. (7)
  g.Y = -dot(rY, dc);                                           // Eq. (2)
  g.Z = -dot(rZ, dc);
  g.rho = tip_radius - g.penetration;
  const T ms = -s;
  const V3<T> n = ms * rX;
  g.point = fk.tip + g.rho * n;
  const V3<T> d = g.point - x;

  // ∂Δr/∂(q_i, x, θ): Eq. (7) differentiated; δr_X = δθ × r_X.
  g.grad_q = lanes::scaled_transpose_times(ms, fk.J0, rX);  // Eigen: (−s J0ᵀ) r_X
  g.grad_x = s * rX;
  g.grad_theta = s * cross(rX, dc);
  g.penetration_rate = s * (dot(cross(w, rX), dc) + dot(rX, xd - fk.tip_velocity));

  // v_rel = G v with G = [−J0 + ρ [n×] J_ω | I | −[d×]] (finger i's columns),
  // so a row cᵀ G follows from cᵀ [a×] w = c · (a × w) = (c × a) · w:
  // cᵀ [n×] J_ω = (c × n)ᵀ J_ω and −cᵀ [d×] = −(c × d)ᵀ.
  const V3<T> cy = ms * rY, cz = s * rZ;  // Eqs. (4)–(5) sign convention
  const M3<T> mJ0{{-fk.J0.col[0], -fk.J0.col[1], -fk.J0.col[2]}};
  g.y_q =
      lanes::transpose_times(mJ0, cy) + lanes::scaled_transpose_times(g.rho, fk.Jw, cross(cy, n));
  g.z_q =
      lanes::transpose_times(mJ0, cz) + lanes::scaled_transpose_times(g.rho, fk.Jw, cross(cz, n));
  g.y_x = cy;
  g.z_x = cz;
  g.y_theta = -cross(cy, d);
  g.z_theta = -cross(cz, d);

  // Ȧv: d/dt of c·v_rel with v fixed; ċ = ω × c for c ∈ {c_y, c_z}.
  const V3<T> wt = fk.omega;
  const V3<T> v_rel = ((xd + cross(w, d)) - fk.tip_velocity) - g.rho * cross(wt, n);
  const T rho_dot = -g.penetration_rate;
  const V3<T> n_dot = ms * cross(w, rX);
  const V3<T> d_dot = ((fk.tip_velocity - xd) + rho_dot * n) + g.rho * n_dot;
  const V3<T> v_rel_dot = (((cross(w, d_dot) - fk.tip_bias) - rho_dot * cross(wt, n)) -
                           g.rho * cross(fk.omega_bias, n)) -
                          g.rho * cross(wt, n_dot);
  g.bias_y = dot(cross(w, cy), v_rel) + dot(cy, v_rel_dot);
  g.bias_z = dot(cross(w, cz), v_rel) + dot(cz, v_rel_dot);
  return g;
}

V3<double> v3(const double* v) {
  return {v[0], v[1], v[2]};
}
V3<double> v3(const Vec3& v) {
  return v3(v.data());
}

Object object(const Mat3& R, const Vec3& x, const Vec3& xd, const Vec3& w) {
  return {v3(R.data()), v3(R.data() + 3), v3(R.data() + 6), v3(x), v3(xd), v3(w)};
}

template <int L, class T>
[[gnu::always_inline]] inline void put(RowVec12& row, int at, const V3<T>& v) {
  row(at) = lane<L>(v.x);
  row(at + 1) = lane<L>(v.y);
  row(at + 2) = lane<L>(v.z);
}
template <int L, class T>
[[gnu::always_inline]] inline void put(Vec3& out, const V3<T>& v) {
  out(0) = lane<L>(v.x);
  out(1) = lane<L>(v.y);
  out(2) = lane<L>(v.z);
}

/// Lane L of r into finger's ContactGeometry (finger's columns, the other
/// finger's zero).
template <int L, class T>
[[gnu::always_inline]] inline void store(int finger, const Geometry<T>& r, ContactGeometry& g) {
  const int qc = 3 * finger, other = 3 - qc;
  constexpr V3<double> zero{0.0, 0.0, 0.0};
  g.side = finger == 0 ? -1.0 : 1.0;
  g.penetration = lane<L>(r.penetration);
  g.Y = lane<L>(r.Y);
  g.Z = lane<L>(r.Z);
  g.rho = lane<L>(r.rho);
  put<L>(g.point, r.point);
  put<0>(g.grad_penetration, other, zero);
  put<L>(g.grad_penetration, qc, r.grad_q);
  put<L>(g.grad_penetration, 6, r.grad_x);
  put<L>(g.grad_penetration, 9, r.grad_theta);
  g.penetration_rate = lane<L>(r.penetration_rate);
  put<0>(g.row_y, other, zero);
  put<0>(g.row_z, other, zero);
  put<L>(g.row_y, qc, r.y_q);
  put<L>(g.row_z, qc, r.z_q);
  put<L>(g.row_y, 6, r.y_x);
  put<L>(g.row_z, 6, r.z_x);
  put<L>(g.row_y, 9, r.y_theta);
  put<L>(g.row_z, 9, r.z_theta);
  g.bias_y = lane<L>(r.bias_y);
  g.bias_z = lane<L>(r.bias_z);
}

M3<double> m3(const Mat3& m) {
  return {{v3(m.data()), v3(m.data() + 3), v3(m.data() + 6)}};
}

Tip<double> tip(const FingerKinematics& k) {
  return {v3(k.tip),        v3(k.tip_velocity), v3(k.tip_bias), v3(k.omega),
          v3(k.omega_bias), m3(k.J0),           m3(k.Jw)};
}

/// Finger 0's entries in lane 0, finger 1's in lane 1 (from 3 doubles at a, b).
V3<Pair> pair(const double* a, const double* b) {
  return {Pair{a[0], b[0]}, Pair{a[1], b[1]}, Pair{a[2], b[2]}};
}
V3<Pair> pair(const Vec3& a, const Vec3& b) {
  return pair(a.data(), b.data());
}
M3<Pair> pair(const Mat3& a, const Mat3& b) {
  return {{pair(a.data(), b.data()), pair(a.data() + 3, b.data() + 3),
           pair(a.data() + 6, b.data() + 6)}};
}

}  // namespace

void contact_geometry(int finger, const HandParams& p, const Mat3& R, const Vec3& x, const Vec3& xd,
                      const Vec3& w, const FingerKinematics& fk, ContactGeometry& g) {
  const double s = finger == 0 ? -1.0 : 1.0;  // (−1)^i with i = finger + 1
  store<0>(finger, evaluate<double>(s, p.tip_radius, p.half_width(), object(R, x, xd, w), tip(fk)),
           g);
}

TORSIM_AVX_CLONES void contact_geometry_both(const HandParams& p, const Mat3& R, const Vec3& x, const Vec3& xd,
                           const Vec3& w, const std::array<FingerKinematics, 2>& fk,
                           std::array<ContactGeometry, 2>& g) {
  const FingerKinematics &a = fk[0], &b = fk[1];
  const Tip<Pair> t{
      pair(a.tip, b.tip),     pair(a.tip_velocity, b.tip_velocity), pair(a.tip_bias, b.tip_bias),
      pair(a.omega, b.omega), pair(a.omega_bias, b.omega_bias),     pair(a.J0, b.J0),
      pair(a.Jw, b.Jw)};
  const Geometry<Pair> r =
      evaluate<Pair>(Pair{-1.0, 1.0}, p.tip_radius, p.half_width(), object(R, x, xd, w), t);
  store<0>(0, r, g[0]);
  store<1>(1, r, g[1]);
}

}  // namespace torsim
