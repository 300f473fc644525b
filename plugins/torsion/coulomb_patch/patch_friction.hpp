// Friction limits of a circular contact patch spinning about its normal,
// shared by `coulomb-patch` and `lugre-spin`.
//
//   M_max = c_p μ a f_i
// with a the patch radius and c_p from the pressure distribution over the
// patch: 3π/16 for Hertz pressure, 2/3 for uniform pressure (the ratio of
// the spin friction torque to μ f a). The radius is geometric,
// a = √(2 r Δr − Δr²) (a sphere of radius r cut at depth Δr), or the power
// law a = c N^γ of Xydas & Kao (1999) for soft fingers (N = f_i).
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "torsim/contact.hpp"
#include "torsim/params.hpp"

namespace torsim::plugins {

struct PatchFriction {
  double c_p = 3 * 3.14159265358979323846 / 16;
  bool power_law = false;
  double c = 0, gamma = 0;

  explicit PatchFriction(const ParamSet& p)
      : c_p(p.choice("pressure") == "hertz" ? 3 * 3.14159265358979323846 / 16 : 2.0 / 3.0),
        power_law(p.choice("radius_law") == "power"),
        c(p.real("radius_coefficient")),
        gamma(p.real("radius_exponent")) {}

  static std::vector<ParamSpec> params() {
    return {choice_param("pressure", "hertz", {"hertz", "uniform"},
                         "patch pressure: hertz (c_p = 3 pi/16) or uniform (c_p = 2/3)"),
            choice_param("radius_law", "geometric", {"geometric", "power"},
                         "patch radius: geometric sqrt(2 r dr - dr^2), or power c N^gamma"),
            real_param("radius_coefficient", "m/N^gamma", 4.0e-3, 0, 1,
                       "c of the Xydas-Kao law a = c N^gamma"),
            real_param("radius_exponent", "1", 1.0 / 3.0, 0, 1,
                       "gamma of the Xydas-Kao law (1/3 for a Hertzian, linear-elastic tip)")};
  }

  double radius(const ContactState& ct) const {
    const double f = std::max(ct.normal_force, 0.0);
    if (power_law) return c * std::pow(f, gamma);
    return std::sqrt(
        std::max(2 * ct.radius * ct.penetration - ct.penetration * ct.penetration, 0.0));
  }
  /// M_max / μ [N·m].
  double limit_per_mu(const ContactState& ct) const {
    return c_p * radius(ct) * std::max(ct.normal_force, 0.0);
  }
};

}  // namespace torsim::plugins
