// The hand's and the object's physical parameters (docs/model.md §1, Table I).
#pragma once

#include <array>
#include <cmath>

#include "torsim/types.hpp"

namespace torsim {

struct HandParams {
  std::array<double, 3> link_length{0.070, 0.030, 0.024};    ///< l1, l2, l3 [m]
  std::array<double, 3> link_mass{0.31, 0.31, 0.14};         ///< m1, m2, m3 [kg]
  double tip_radius = 0.015;                                 ///< r [m]
  std::array<Vec3, 2> base{Vec3(0, 0, 0), Vec3(0.1, 0, 0)};  ///< b_1, b_2 [m]
  double object_mass = 0.0021;                               ///< m [kg]
  double object_size = 0.048;                                ///< cube edge 2W [m]
  double gravity = 9.81;                                     ///< g [m/s²]
  double gamma = 1000;  ///< constraint stabilization rate γ [1/s]
  /// contact.friction: μ, and the patch's pressure, which gives the
  /// limit-surface constant c of (|F_t|/μf)² + (|M|/(c μ f a))² ≤ 1 and the
  /// patch radius a (docs/model.md §8): Hertzian, c = 3π/16 with Hertz's
  /// radius √(r Δr); uniform, c = 2/3 with the geometric radius √(2rΔr − Δr²)
  enum class Patch { Hertz, Uniform };
  double friction_mu = 1.0;
  Patch patch = Patch::Hertz;
  double friction_c = 3 * 3.14159265358979323846 / 16;
  double poisson = 0.5;  ///< the fingertip's Poisson ratio ν (contact.friction.poisson)

  double half_width() const { return 0.5 * object_size; }
  /// The friction patch's radius at penetration dr (0 out of contact) [m]:
  /// Hertz's contact radius √(r Δr) of a sphere of radius r pressed Δr into a
  /// plane, or, for a uniform pressure, the chord √(2rΔr − Δr²) of the sphere
  /// cut at depth Δr (the area b_f and b_ω use).
  double patch_radius(double dr) const {
    const double a2 = patch == Patch::Hertz ? tip_radius * dr : 2 * tip_radius * dr - dr * dr;
    return a2 > 0 ? std::sqrt(a2) : 0.0;
  }
  /// Principal inertia of the cube, m a²/6 [kg·m²].
  double object_inertia() const { return object_mass * object_size * object_size / 6.0; }
};

}  // namespace torsim
