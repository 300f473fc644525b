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

}  // namespace

void contact_geometry(int finger, const HandParams& p, const Mat3& R, const Vec3& x, const Vec3& xd,
                      const Vec3& w, const FingerKinematics& fk, ContactGeometry& g) {
  geometry(finger, p, R, x, xd, w, fk, g);
}

TORSIM_AVX_CLONES void contact_geometry_both(const HandParams& p, const Mat3& R, const Vec3& x,
                                             const Vec3& xd, const Vec3& w,
                                             const std::array<FingerKinematics, 2>& fk,
                                             std::array<ContactGeometry, 2>& g) {
  for (int i = 0; i < 2; ++i) geometry(i, p, R, x, xd, w, fk[i], g[i]);
}

}  // namespace torsim
