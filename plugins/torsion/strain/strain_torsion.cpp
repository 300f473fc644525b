#include "strain_torsion.hpp"

namespace torsim::plugins {

StrainTorsion::StrainTorsion(const ParamSet& p, Coupling coupling)
    : coupling_(coupling),
      k_omega_(p.real("k_omega")),
      b_omega_(p.real("b_omega")),
      area_scaled_(p.choice("k_omega_scaling") == "area-scaled"),
      lubkin_(p.choice("k_omega_scaling") == "lubkin"),
      follow_(p.choice("area") == "follow") {}

std::vector<ParamSpec> StrainTorsion::params() {
  return {
      real_param("k_omega", "N*m/rad (literal) or N/(m*rad) (area-scaled)", 100, 0, 1e12,
                 "torsional stiffness k_omega of K = k/2 |Omega_obj - Omega_q|^2 (Table I: 100)"),
      choice_param("k_omega_scaling", "area-scaled", {"area-scaled", "literal", "lubkin"},
                   "literal: k_omega in N*m/rad; area-scaled: k_omega * pi (2 r dr - dr^2); "
                   "lubkin: Lubkin's 16 G a^3 / 3 from the normal law's stiffness at t = 0 "
                   "(k_omega unused)"),
      choice_param("area", "frozen", {"frozen", "follow"},
                   "contact area for area-scaled k_omega: at dr(0) (frozen) or at dr(t) (follow)"),
      real_param("b_omega", "N*m*s/(rad*m^2)", 30, 0, 1e12,
                 "torsional damping per contact area: b = b_omega * pi (2 r dr - dr^2) (Table I)"),
  };
}

void StrainTorsion::do_initial_state(const ContactState&, StateOut z) const {
  for (double& v : z) v = 0;  // Ω_obj(0) = Ω_qi(0) = 0
}

double StrainTorsion::stiffness(const ContactState& c) const {
  if (lubkin_) return c.elastic.lubkin();
  const double dr_k = follow_ ? c.penetration : c.penetration0;
  return area_scaled_ ? k_omega_ * ContactState::area(c.radius, dr_k) : k_omega_;
}

TorsionModel::PatchStrain StrainTorsion::do_patch_strain(const ContactState& c, StateIn z) const {
  const double k = stiffness(c);
  PatchStrain p;
  p.moment = coupling_ == Coupling::SpinOnly ? Vec3(k * z[0] * c.normal) : Vec3(k * Vec3(z[0], z[1], z[2]));
  p.stiffness = k;
  p.damping = b_omega_ * ContactState::area(c.radius, c.penetration);
  if (coupling_ != Coupling::SpinOnly) {  // the 3-vector strain resists tilting too
    p.tilt_stiffness = p.stiffness;
    p.tilt_damping = p.damping;
  }
  return p;
}

void StrainTorsion::do_relieve(const ContactState& c, StateIn, const Vec3& sigma,
                               StateOut zdot) const {
  if (coupling_ == Coupling::SpinOnly) {
    zdot[0] -= c.normal.dot(sigma);  // only the spin is strained
    return;
  }
  for (int a = 0; a < 3; ++a) zdot[static_cast<std::size_t>(a)] -= sigma(a);
}

TorsionModel::Result StrainTorsion::do_evaluate(const ContactState& c, StateIn z,
                                                StateOut zdot) const {
  const double k = stiffness(c);
  const double b = b_omega_ * ContactState::area(c.radius, c.penetration);
  const Vec3 slip = c.omega_object - c.omega_tip;  // ω − J_ωi q̇_i
  Result r;
  double strain2 = 0;  // ‖s‖² (or φ²)
  if (coupling_ == Coupling::SpinOnly) {
    const double spin = c.normal.dot(slip);
    zdot[0] = spin;
    const double M = k * z[0] + b * spin;
    r.object_torque = -M * c.normal;
    r.finger_torque = c.J_omega.transpose() * (M * c.normal);
    strain2 = z[0] * z[0];
    r.dissipation = b * spin * spin;
  } else {
    const Vec3 s(z[0], z[1], z[2]);
    zdot[0] = slip.x();
    zdot[1] = slip.y();
    zdot[2] = slip.z();
    const Vec3 elastic = k * s;
    const Vec3 damping = b * slip;
    r.object_torque = -elastic - damping;  // Eq. (13)
    if (coupling_ == Coupling::Consistent) {
      r.finger_torque = c.J_omega.transpose() * (elastic + damping);
    } else {
      r.finger_torque = (c.J_omega - c.J_omega0).transpose() * elastic +
                        c.J_omega.transpose() * damping;  // Eq. (11)
    }
    strain2 = s.squaredNorm();
    r.dissipation = b * slip.squaredNorm();  // 2 T_ωi, Eq. (10)
  }
  r.energy = 0.5 * k * strain2;  // Eq. (9)
  if (area_scaled_ && follow_) {
    // ∂K/∂Δr = k_ω π (2r − 2Δr) ‖s‖² / 2, acting along ∂Δr like a normal force.
    r.normal_force =
        0.5 * k_omega_ * 3.14159265358979323846 * (2 * c.radius - 2 * c.penetration) * strain2;
  }
  return r;
}

}  // namespace torsim::plugins
