#include "lugre_spin.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace torsim::plugins {

LugreSpin::LugreSpin(const ParamSet& p)
    : patch_(p),
      k_omega_(p.real("k_omega")),
      b_omega_(p.real("b_omega")),
      mu_(p.real("mu")),
      mu_s_(p.real("mu_s")),
      v_s_(p.real("v_s")),
      relax_max_(p.real("relax_max")),
      area_scaled_(p.choice("k_omega_scaling") == "area-scaled") {}

std::vector<ParamSpec> LugreSpin::params() {
  std::vector<ParamSpec> v = {
      real_param("k_omega", "N*m/rad (literal) or N/(m*rad) (area-scaled)", 100, 0, 1e12,
                 "bristle stiffness sigma0 (the paper's k_omega)"),
      choice_param("k_omega_scaling", "area-scaled", {"area-scaled", "literal"},
                   "literal: k_omega in N*m/rad; area-scaled: k_omega * pi (2 r dr0 - dr0^2)"),
      real_param("b_omega", "N*m*s/(rad*m^2)", 30, 0, 1e12,
                 "spin damping per contact area (the paper's b_omega)"),
      real_param("mu", "1", 1.0, 0, 1e12, "Coulomb friction coefficient (M_c = c_p mu a f)"),
      real_param("mu_s", "1", 1.2, 0, 1e12, "static friction coefficient (M_s = c_p mu_s a f)"),
      real_param("v_s", "rad/s", 0.05, 1e-9, 1e6, "Stribeck spin rate"),
      real_param("relax_max", "1/s", 1e4, 1, 1e12,
                 "cap of the bristle relaxation rate sigma0 |s| / g (near contact loss)")};
  for (ParamSpec& s : PatchFriction::params()) v.push_back(std::move(s));
  return v;
}

double LugreSpin::sigma0(const ContactState& c) const {
  return area_scaled_ ? k_omega_ * ContactState::area(c.radius, c.penetration0) : k_omega_;
}

void LugreSpin::do_state_edges(const ContactState& c, StateOut edge) const {
  const double s0 = sigma0(c);
  edge[0] = s0 > 0 ? patch_.limit_per_mu(c) * std::max(mu_, mu_s_) / s0
                   : std::numeric_limits<double>::quiet_NaN();
}

TorsionModel::Result LugreSpin::do_evaluate(const ContactState& c, StateIn z, StateOut zdot) const {
  const double sigma0 = this->sigma0(c);
  const double b = b_omega_ * ContactState::area(c.radius, c.penetration);
  const double spin = c.normal.dot(c.omega_object - c.omega_tip);
  const double unit = patch_.limit_per_mu(c);  // c_p a f
  const double g =
      std::max(unit * (mu_ + (mu_s_ - mu_) * std::exp(-(spin / v_s_) * (spin / v_s_))), 1e-15);
  const double relax = std::min(sigma0 * std::abs(spin) / g, relax_max_);
  zdot[0] = spin - relax * z[0];
  const double M = sigma0 * z[0] + b * spin;
  Result r = Result::spin(c, M);
  r.energy = 0.5 * sigma0 * z[0] * z[0];
  r.dissipation = sigma0 * relax * z[0] * z[0] + b * spin * spin;
  return r;
}

}  // namespace torsim::plugins
