// What the contact models see (ContactState) and the constraint matrix, each
// assembled here and nowhere else (hand_eval.hpp).
#include "hand_eval.hpp"

namespace torsim::model_detail {

void assemble_contact(ContactState& c, const HandParams& p, const ContactGeometry& g,
                      const Vec3& w, const FingerKinematics& fk, const Vec3& qdot) {
  c.normal_force = 0;  // the normal model's, once it has run (model_forces.cpp)
  c.penetration = g.penetration;
  c.penetration_rate = g.penetration_rate;
  c.normal = g.normal;  // r_X, r_Y, r_Z on the cube's faces
  c.tangent_y = g.tangent_y;
  c.tangent_z = g.tangent_z;
  c.curvature = g.curvature;
  c.omega_object = w;
  c.omega_tip = fk.omega;
  c.qdot = qdot;
  c.J_omega = fk.Jw;
  c.mu = p.friction_mu;
  c.patch_c = p.friction_c;
  c.patch_exponent = p.patch == HandParams::Patch::Hertz ? 0.5 : 0.0;
  c.patch_radius = p.patch_radius(c.penetration);
}

void assemble_constraints(const std::array<ContactGeometry, kFingers>& g,
                          Eigen::Matrix<double, 4, 12>& A, Eigen::Vector4d& bias) {
  for (int i = 0; i < kFingers; ++i) {
    A.row(2 * i) = g[i].row_y;
    A.row(2 * i + 1) = g[i].row_z;
    bias(2 * i) = g[i].bias_y;
    bias(2 * i + 1) = g[i].bias_z;
  }
}

}  // namespace torsim::model_detail
