#include "torsim/contact_geometry.hpp"

namespace torsim {
namespace {
Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}
}  // namespace

void contact_geometry(int finger, const HandParams& p, const Mat3& R, const Vec3& x,
                      const Vec3& xd, const Vec3& w, const FingerKinematics& fk,
                      ContactGeometry& g) {
  const double s = finger == 0 ? -1.0 : 1.0;  // (−1)^i with i = finger + 1
  const Vec3 rX = R.col(0), rY = R.col(1), rZ = R.col(2);
  const Vec3 dc = x - fk.tip;
  g.side = s;
  g.penetration = p.tip_radius + p.half_width() + s * rX.dot(dc);  // Eq. (7)
  g.Y = -rY.dot(dc);                                                // Eq. (2)
  g.Z = -rZ.dot(dc);
  g.rho = p.tip_radius - g.penetration;
  const Vec3 n = -s * rX;
  g.point = fk.tip + g.rho * n;
  const Vec3 d = g.point - x;

  // ∂Δr/∂(q_i, x, θ): Eq. (7) differentiated; δr_X = δθ × r_X.
  const int qc = 3 * finger;
  g.grad_penetration.setZero();
  g.grad_penetration.segment<3>(qc) = -s * (fk.J0.transpose() * rX);
  g.grad_penetration.segment<3>(6) = s * rX;
  g.grad_penetration.segment<3>(9) = s * rX.cross(dc);
  g.penetration_rate = s * ((w.cross(rX)).dot(dc) + rX.dot(xd - fk.tip_velocity));

  // v_rel = G v with G = [−J0 + ρ [n×] J_ω | I | −[d×]] (finger i's columns).
  const Mat3 Gq = -fk.J0 + g.rho * skew(n) * fk.Jw;
  const Mat3 Gw = -skew(d);
  const Vec3 cy = -s * rY, cz = s * rZ;  // Eqs. (4)–(5) sign convention
  g.row_y.setZero();
  g.row_z.setZero();
  g.row_y.segment<3>(qc) = cy.transpose() * Gq;
  g.row_z.segment<3>(qc) = cz.transpose() * Gq;
  g.row_y.segment<3>(6) = cy.transpose();
  g.row_z.segment<3>(6) = cz.transpose();
  g.row_y.segment<3>(9) = cy.transpose() * Gw;
  g.row_z.segment<3>(9) = cz.transpose() * Gw;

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

}  // namespace torsim
