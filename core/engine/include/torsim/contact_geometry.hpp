// Contact geometry of fingertip i on its face of the cube (docs/model.md §2).
//
// Finger 1 touches the −X face, finger 2 the +X face; s_i = (−1)^i.
//   Δr_i = r + W + s_i r_Xᵀ(x − x_0i)                        Eq. (7)
//   Y_i = −r_Yᵀ(x − x_0i),  Z_i = −r_Zᵀ(x − x_0i)            Eq. (2)
// The contact point is p_i = x_0i + ρ_i n_i with ρ_i = r − Δr_i and
// n_i = −s_i r_X (from the tip centre towards the face). Rolling without
// slip (1) says the tangential components of the velocity of the object's
// material point at p_i minus the fingertip's material point vanish:
//   v_rel = ẋ + ω × (p_i − x) − ẋ_0i − ρ_i (J_ωi q̇_i) × n_i
//   Y row: −s_i r_Yᵀ v_rel = 0,  Z row: s_i r_Zᵀ v_rel = 0       Eqs. (4)–(5)
// which are the paper's rows with the typo in Z_ωi corrected (ρ r_Yᵀ). Both
// rows are derived here from v_rel and nowhere else. Ȧv is the exact time
// derivative of the rows along the motion with v held fixed.
//
// On a curved surface (a Shape without flat faces, docs/model.md §2) the same
// law holds with the face's quantities taken at the surface point p_o nearest
// the tip centre c_o = Rᵀ(x_0i − x) (Shape::nearest): n = R n_o outward,
// Δr_i = r − h, p_i = x_0i − h n, and the contact frame N_i = s_i n (r_X on
// the cube), t_Y ∝ (I − N Nᵀ) r_Y, t_Z = N × t_Y; rows c_Y = −s_i t_Y,
// c_Z = s_i t_Z. Ȧv needs ṅ = ω × n + R S_o ṗ_o, the contact point's motion
// over the surface from Montana's kinematics
//   (I + h S) ṗ = (I − n nᵀ)(ẋ_0i − ẋ − ω × (x_0i − x))   (world frame).
// On a plane the curved geometry is the flat one (a test checks it).
#pragma once

#include <array>

#include "torsim/export.hpp"
#include "torsim/hand.hpp"
#include "torsim/kinematics.hpp"
#include "torsim/shape.hpp"

namespace torsim {

struct ContactGeometry {
  double side = 0;                ///< s_i = (−1)^i
  double penetration = 0;         ///< Δr_i [m]
  double penetration_rate = 0;    ///< dΔr_i/dt [m/s]
  double rho = 0;                 ///< ρ_i = r − Δr_i [m]
  double Y = 0, Z = 0;  ///< Eq. (2): the contact point's y and z in the object's frame [m]
  Vec3 point = Vec3::Zero();      ///< p_i [m]
  /// The contact frame: N_i (r_X on the cube's faces), t_Y, t_Z [1]
  Vec3 normal = Vec3::UnitX(), tangent_y = Vec3::UnitY(), tangent_z = Vec3::UnitZ();
  /// The surface's normal curvatures along t_Y and t_Z and its twist t_Yᵀ S t_Z (0 on a plane) [1/m]
  Vec3 curvature = Vec3::Zero();
  RowVec12 row_y, row_z;          ///< Pfaffian rows over v = (q̇_1, q̇_2, ẋ, ω)
  double bias_y = 0, bias_z = 0;  ///< (Ȧ v) for each row [m/s²]
  RowVec12 grad_penetration;  ///< ∂Δr_i/∂(q_1, q_2, x, θ), so that Δṙ_i = grad · v [1 or m]
};

/// finger ∈ {0, 1}; R = (r_X, r_Y, r_Z); v = (q̇_1, q̇_2, ẋ, ω).
TORSIM_API void contact_geometry(int finger, const HandParams& p, const Mat3& R, const Vec3& x,
                                 const Vec3& xd, const Vec3& w, const FingerKinematics& fk,
                                 ContactGeometry& g);

/// The same on a curved surface: the shape's nearest point to the tip centre
/// (flat_faces() or not: on a face it equals contact_geometry()).
TORSIM_API void contact_geometry_curved(int finger, const HandParams& p, const Shape& shape,
                                        const Mat3& R, const Vec3& x, const Vec3& xd,
                                        const Vec3& w, const FingerKinematics& fk,
                                        ContactGeometry& g);

/// Both contacts at once, g[i] for finger i: contact_geometry(i, …) for each (in
/// the AVX clone where the CPU has it: torsim/detail/avx_clones.hpp), or
/// contact_geometry_curved(i, …) when `curved` is a shape.
TORSIM_API void contact_geometry_both(const HandParams& p, const Shape* curved, const Mat3& R,
                                      const Vec3& x, const Vec3& xd, const Vec3& w,
                                      const std::array<FingerKinematics, 2>& fk,
                                      std::array<ContactGeometry, 2>& g);

}  // namespace torsim
