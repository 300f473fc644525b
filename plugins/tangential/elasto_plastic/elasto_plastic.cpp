#include "elasto_plastic.hpp"

#include <algorithm>
#include <cmath>

namespace torsim::plugins {

ElastoPlastic::ElastoPlastic(const ParamSet& p)
    : k_(p.real("stiffness")),
      b_(p.real("damping")),
      breakaway_(p.real("breakaway")),
      kappa_(p.real("return_rate")),
      preload_(p.choice("preload") == "rolling"),
      mindlin_(p.choice("stiffness_law") == "mindlin") {}

double ElastoPlastic::stiffness(const ContactState& c) const {
  return mindlin_ ? c.elastic.mindlin() : k_;
}

std::vector<ParamSpec> ElastoPlastic::params() {
  return {real_param("stiffness", "N/m", 2000, 1e-3, 1e12,
                     "tangential (shear) stiffness k_t of the fingertip's bristles"),
          real_param("damping", "N*s/m", 0.2, 0, 1e9,
                     "viscous shear damping b_t on the sliding velocity (parallel to the patch)"),
          real_param("breakaway", "1", 0.8, 0, 0.999,
                     "fraction eta_ba of the limit surface below which the bristles only stick"),
          real_param("return_rate", "1/s", 1e3, 0, 1e9,
                     "rate kappa at which a friction pair outside a shrinking limit surface "
                     "returns to it"),
          choice_param("preload", "rolling", {"rolling", "none"},
                       "initial bristle deflection: the rolling force at t = 0 / k_t, or zero"),
          choice_param("stiffness_law", "given", {"given", "mindlin"},
                       "k_t: the stiffness parameter, or Mindlin's 8 G a / (2 - nu) from the "
                       "normal law's stiffness at t = 0 (contact.friction.poisson)")};
}

void ElastoPlastic::do_initial_state(const ContactState& c, StateOut z) const {
  const double k = stiffness(c);
  z[0] = preload_ ? c.initial_force(0) / k : 0.0;
  z[1] = preload_ ? c.initial_force(1) / k : 0.0;
  z[2] = 0;
}

TangentialModel::Result ElastoPlastic::do_evaluate(const ContactState& c, StateIn z,
                                                   StateOut zdot) const {
  // Limits of the friction pair; a vanishing patch or force (at contact loss)
  // is kept just positive so that the pair is returned to the surface by κ.
  const double k_ = stiffness(c);  // (shadows the parameter: Mindlin's, if asked for)
  const double f = std::max(c.normal_force, 1e-12);
  const double nF = 1.0 / (c.mu * f);
  const double nM = 1.0 / std::max(c.patch_c * c.mu * f * c.patch_radius, 1e-15);
  const double Fy = k_ * z[0], Fz = k_ * z[1], Ms = c.strain_moment;
  const double ey = Fy * nF, ez = Fz * nF, es = Ms * nM;  // η = N W
  const double r2 = ey * ey + ez * ez + es * es, r = std::sqrt(r2);
  const Eigen::Vector2d& v = c.slip_velocity;
  const double kp = c.strain_stiffness;

  double alpha = 0;  // Dupont's elasto-plastic transition
  if (r >= 1) {
    alpha = 1;
  } else if (r > breakaway_) {
    alpha = 0.5 * (1 + std::sin(3.14159265358979323846 * (r - 0.5 * (1 + breakaway_)) /
                                (1 - breakaway_)));
  }
  const double den = k_ * (ey * ey + ez * ez) * nF * nF + kp * es * es * nM * nM;  // ηᵀNKNη
  double rate = 0;                                                                // λ̇ of (2)
  if (den > 0) {
    const double loading = k_ * nF * (ey * v(0) + ez * v(1)) + kp * nM * es * c.spin;  // ηᵀNKu
    rate = (alpha * std::max(loading, 0.0) + kappa_ * std::max(r - 1, 0.0) * r) / den;
  }
  zdot[0] = v(0) - rate * ey * nF;  // (1)
  zdot[1] = v(1) - rate * ez * nF;
  Result out;
  out.spin_slip = rate * es * nM;
  zdot[2] = out.spin_slip;
  out.force = Eigen::Vector2d(Fy + b_ * v(0), Fz + b_ * v(1));
  out.energy = 0.5 * k_ * (z[0] * z[0] + z[1] * z[1]);
  out.dissipation = rate * r2 + b_ * v.squaredNorm();
  return out;
}

}  // namespace torsim::plugins
