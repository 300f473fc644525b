// The friction demand of a sample (hand_system.hpp's header comment): what
// the contact carries against what its patch can, for contact.friction's μ
// and c.
#include <cmath>
#include <limits>

#include "torsim/hand_system.hpp"

namespace torsim {

FrictionDemand friction_demand(const Sample& s, int i, const HandParams& p) {
  FrictionDemand d;
  const double f = s.normal_force[i];
  const double a = p.patch_radius(s.penetration[i]);
  const double Ft = s.tangential_force[i].norm(), M = std::abs(s.spin_moment[i]);
  const double Mt = s.tilt_moment[i].norm();
  const double inf = std::numeric_limits<double>::infinity();
  const double rt = f > 0 ? Ft / f : (Ft > 0 ? inf : 0.0);
  const double rm = f > 0 && a > 0 ? M / (f * a) : (M > 0 ? inf : 0.0);
  const double c = p.friction_c, mu = p.friction_mu;
  d.patch_radius = a;
  d.tangential_ratio = rt;
  d.torsional_ratio = rm;
  d.mu_needed = std::sqrt(rt * rt + (rm / c) * (rm / c));
  d.rolling_ratio = f > 0 && a > 0 ? Mt / (f * a) : (Mt > 0 ? inf : 0.0);
  d.utilization = (rt / mu) * (rt / mu) + (rm / (c * mu)) * (rm / (c * mu));
  return d;
}

}  // namespace torsim
