// The hand's and the object's physical parameters (docs/model.md §1, Table I).
#pragma once

#include <array>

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
  /// contact.friction: μ and the limit-surface constant c (3π/16 Hertzian
  /// pressure, 2/3 uniform) of (|F_t|/μf)² + (|M|/(c μ f a))² ≤ 1 (docs/model.md §8)
  double friction_mu = 1.0;
  double friction_c = 3 * 3.14159265358979323846 / 16;

  double half_width() const { return 0.5 * object_size; }
  /// Principal inertia of the cube, m a²/6 [kg·m²].
  double object_inertia() const { return object_mass * object_size * object_size / 6.0; }
};

}  // namespace torsim
