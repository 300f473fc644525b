#include "torsim/contact_geometry.hpp"

#include "torsim/detail/avx_clones.hpp"

namespace torsim {
namespace {

/// One contact (inlined into both callers); s is its side s_i = (−1)^i.
[[gnu::always_inline]] inline void geometry(int finger, const HandParams& p, const Mat3& R,
                                            const Vec3& x, const Vec3& xd, const Vec3& w,
                                            const FingerKinematics& fk, ContactGeometry& g) {
  const double s = finger == 0 ? -1.0 : 1.0;
  const Vec3 rX = R.col(0), rY = R.col(1), rZ = R.col(2);
  const Vec3 dc = x - fk.tip;
  g.side = s;
  g.normal = rX;
  g.tangent_y = rY;
  g.tangent_z = rZ;
  g.penetration = p.tip_radius + p.half_width() + s * rX.dot(dc);  // Eq. (7)
  g.Y = -rY.dot(dc);                                               // Eq. (2)
  g.Z = -rZ.dot(dc);
  g.rho = p.tip_radius - g.penetration;
  const Vec3 n = -s * rX;
  g.point = fk.tip + g.rho * n;
  const Vec3 d = g.point - x;
  const int qc = 3 * finger, other = 3 - qc;

  // ∂Δr/∂(q_i, x, θ): Eq. (7) differentiated; δr_X = δθ × r_X.
  g.grad_penetration.segment<3>(other).setZero();
  g.grad_penetration.segment<3>(qc) = -s * (fk.J0.transpose() * rX);
  g.grad_penetration.segment<3>(6) = s * rX;
  g.grad_penetration.segment<3>(9) = s * rX.cross(dc);
  g.penetration_rate = s * ((w.cross(rX)).dot(dc) + rX.dot(xd - fk.tip_velocity));

  // v_rel = G v with G = [−J0 + ρ [n×] J_ω | I | −[d×]] (finger i's columns),
  // so a row cᵀ G follows from cᵀ [a×] w = c · (a × w) = (c × a) · w:
  // cᵀ [n×] J_ω = (c × n)ᵀ J_ω and −cᵀ [d×] = −(c × d)ᵀ.
  const Vec3 cy = -s * rY, cz = s * rZ;  // Eqs. (4)–(5) sign convention
  g.row_y.segment<3>(other).setZero();
  g.row_z.segment<3>(other).setZero();
  g.row_y.segment<3>(qc) = -fk.J0.transpose() * cy + g.rho * fk.Jw.transpose() * cy.cross(n);
  g.row_z.segment<3>(qc) = -fk.J0.transpose() * cz + g.rho * fk.Jw.transpose() * cz.cross(n);
  g.row_y.segment<3>(6) = cy;
  g.row_z.segment<3>(6) = cz;
  g.row_y.segment<3>(9) = -cy.cross(d);
  g.row_z.segment<3>(9) = -cz.cross(d);

  // Ȧv: d/dt of c·v_rel with v fixed; ċ = ω × c for c ∈ {c_y, c_z}.
  const Vec3 wt = fk.omega;
  const Vec3 v_rel = xd + w.cross(d) - fk.tip_velocity - g.rho * wt.cross(n);
  const double rho_dot = -g.penetration_rate;
  const Vec3 n_dot = -s * w.cross(rX);
  const Vec3 d_dot = fk.tip_velocity - xd + rho_dot * n + g.rho * n_dot;
  const Vec3 v_rel_dot = w.cross(d_dot) - fk.tip_bias - rho_dot * wt.cross(n) -
                         g.rho * fk.omega_bias.cross(n) - g.rho * wt.cross(n_dot);
  g.bias_y = w.cross(cy).dot(v_rel) + cy.dot(v_rel_dot);
  g.bias_z = w.cross(cz).dot(v_rel) + cz.dot(v_rel_dot);
}

/// One contact on a curved surface (contact_geometry.hpp).
[[gnu::always_inline]] inline void curved(int finger, const HandParams& p, const Shape& shape,
                                          const Mat3& R, const Vec3& x, const Vec3& xd,
                                          const Vec3& w, const FingerKinematics& fk,
                                          ContactGeometry& g) {
  const double s = finger == 0 ? -1.0 : 1.0;
  const Vec3 c_rel = fk.tip - x;
  const Shape::Nearest sn = shape.nearest(R.transpose() * c_rel);
  const Vec3 n = R * sn.normal;
  const Mat3 S = R * sn.curvature * R.transpose();
  const double h = sn.distance;
  g.side = s;
  g.penetration = p.tip_radius - h;
  g.rho = h;
  g.Y = sn.point.y();
  g.Z = sn.point.z();
  g.point = fk.tip - h * n;
  const Vec3 d = g.point - x;
  const int qc = 3 * finger, other = 3 - qc;

  // The contact frame: N = s n, t_Y the unit projection of r_Y on the tangent plane.
  const Vec3 N = s * n, rY = R.col(1);
  const Vec3 u = rY - rY.dot(N) * N;
  const double un = u.norm();
  const Vec3 ty = u / un, tz = N.cross(ty);
  g.normal = N;
  g.tangent_y = ty;
  g.tangent_z = tz;
  const Vec3 Stz = S * tz;
  g.curvature = Vec3(ty.dot(S * ty), tz.dot(Stz), ty.dot(Stz));

  // Δr = r − h with ∂h/∂c = n (the nearest point's envelope): δΔr = −nᵀ(δx_0 − δx − δθ × (x_0 − x)).
  g.grad_penetration.segment<3>(other).setZero();
  g.grad_penetration.segment<3>(qc) = -(fk.J0.transpose() * n);
  g.grad_penetration.segment<3>(6) = n;
  g.grad_penetration.segment<3>(9) = c_rel.cross(n);
  const Vec3 vc = fk.tip_velocity - xd - w.cross(c_rel);  // ċ relative to the body
  const double h_dot = n.dot(vc);
  g.penetration_rate = -h_dot;

  // Montana: (I + h S) ṗ = P v_c in the tangent plane (T = [t_Y t_Z]).
  Eigen::Matrix2d K;
  K << g.curvature(0), g.curvature(2), g.curvature(2), g.curvature(1);
  const Eigen::Vector2d vt(ty.dot(vc), tz.dot(vc));
  const Eigen::Vector2d pt = (Eigen::Matrix2d::Identity() + h * K).inverse() * vt;
  const Vec3 p_slide = pt(0) * ty + pt(1) * tz;  // ṗ over the surface, relative to the body
  const Vec3 n_dot = w.cross(n) + S * p_slide;
  const Vec3 N_dot = s * n_dot;
  const Vec3 rY_dot = w.cross(rY);
  const Vec3 u_dot = rY_dot - (rY_dot.dot(N) + rY.dot(N_dot)) * N - rY.dot(N) * N_dot;
  const Vec3 ty_dot = (u_dot - ty * ty.dot(u_dot)) / un;
  const Vec3 tz_dot = N_dot.cross(ty) + N.cross(ty_dot);

  // Rows as on the face, with c_Y = −s t_Y, c_Z = s t_Z and p − x_0 = −h n.
  const Vec3 cy = -s * ty, cz = s * tz, cy_dot = -s * ty_dot, cz_dot = s * tz_dot;
  const Vec3 n_in = -n;  // from the tip centre towards the surface
  g.row_y.segment<3>(other).setZero();
  g.row_z.segment<3>(other).setZero();
  g.row_y.segment<3>(qc) = -fk.J0.transpose() * cy + h * fk.Jw.transpose() * cy.cross(n_in);
  g.row_z.segment<3>(qc) = -fk.J0.transpose() * cz + h * fk.Jw.transpose() * cz.cross(n_in);
  g.row_y.segment<3>(6) = cy;
  g.row_z.segment<3>(6) = cz;
  g.row_y.segment<3>(9) = -cy.cross(d);
  g.row_z.segment<3>(9) = -cz.cross(d);

  // Ȧv, as on the face: v_rel = ẋ + ω × d − ẋ_0 − h ω_t × n_in.
  const Vec3 wt = fk.omega;
  const Vec3 v_rel = xd + w.cross(d) - fk.tip_velocity - h * wt.cross(n_in);
  const Vec3 n_in_dot = -n_dot;
  const Vec3 d_dot = fk.tip_velocity - xd + h_dot * n_in + h * n_in_dot;
  const Vec3 v_rel_dot = w.cross(d_dot) - fk.tip_bias - h_dot * wt.cross(n_in) -
                         h * fk.omega_bias.cross(n_in) - h * wt.cross(n_in_dot);
  g.bias_y = cy_dot.dot(v_rel) + cy.dot(v_rel_dot);
  g.bias_z = cz_dot.dot(v_rel) + cz.dot(v_rel_dot);
}

}  // namespace

void contact_geometry_curved(int finger, const HandParams& p, const Shape& shape, const Mat3& R,
                             const Vec3& x, const Vec3& xd, const Vec3& w,
                             const FingerKinematics& fk, ContactGeometry& g) {
  curved(finger, p, shape, R, x, xd, w, fk, g);
}

void contact_geometry(int finger, const HandParams& p, const Mat3& R, const Vec3& x, const Vec3& xd,
                      const Vec3& w, const FingerKinematics& fk, ContactGeometry& g) {
  geometry(finger, p, R, x, xd, w, fk, g);
}

TORSIM_AVX_CLONES void contact_geometry_both(const HandParams& p, const Shape* curved_shape,
                                             const Mat3& R, const Vec3& x, const Vec3& xd,
                                             const Vec3& w,
                                             const std::array<FingerKinematics, 2>& fk,
                                             std::array<ContactGeometry, 2>& g) {
  if (curved_shape != nullptr) {
    for (int i = 0; i < 2; ++i) curved(i, p, *curved_shape, R, x, xd, w, fk[i], g[i]);
    return;
  }
  for (int i = 0; i < 2; ++i) geometry(i, p, R, x, xd, w, fk[i], g[i]);
}

}  // namespace torsim
