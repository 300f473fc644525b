// Interface of an object shape (`object.shape`, docs/model.md §2).
//
// A shape is the grasped body's geometry and mass distribution, in the
// object's own frame (origin at its centre of mass, axes its principal axes).
// The engine asks it where the fingertip sphere touches: for the fingertip
// centre c outside the body, the surface point p nearest c, the outward unit
// normal n there, and the surface's curvature, the shape operator
//   S = ∂n/∂p  (along the surface: symmetric, S n = 0; a sphere of radius R has
//               S = (I − n nᵀ)/R, a plane S = 0)              [1/m]
// from which the contact point's motion over the surface follows (Montana's
// contact kinematics, docs/model.md §2):
//   (I + h S) ṗ = (I − n nᵀ) ċ,   h = nᵀ(c − p)
// for the fingertip centre's velocity ċ relative to the body. The body's
// mass is object.mass; the shape gives its principal moments of inertia for
// that mass.
//
// An implementation must provide:
//   - do_nearest(c): p, n, S and h for a c outside the body (h > 0), smooth
//     wherever the surface is; on an edge or a corner, where S is not
//     defined, S is NaN (a run whose contact reaches one stops there, naming
//     the shape);
//   - do_inertia(m): the principal moments (I_x, I_y, I_z) of the body of
//     mass m about its centre [kg·m²];
//   - do_support(u): max over the body of pᵀu for a unit u [m] (the
//     scenario's placement puts each fingertip against the surface point
//     along ∓x: the body must be symmetric about the planes x = 0, y = 0 and
//     z = 0 for that point to lie on the x axis with normal ±x);
//   - do_view(): what the viewer draws;
//   - optionally do_flat_faces(): true when the surface the fingers touch is
//     the pair of planes x = ±support(±x) (a box). The engine then uses the
//     flat-face geometry of the paper (Eqs. (2), (7)), which the curved one
//     reduces to on a plane, and after each accepted step asks nearest() at
//     each fingertip centre: a nearest point off the x face (its normal not
//     ±x: an edge) stops the run with status contact_lost.
// How to check one: torsim's test kit (torsim/testing/model_checks.hpp:
// check_shape) compares the normal with the distance's gradient, the
// curvature with the normal's finite difference along the surface, p + h n
// with c, and the inertia with a Monte Carlo integral over the support.
#pragma once

#include <string>

#include "torsim/plugin_object.hpp"
#include "torsim/types.hpp"

namespace torsim {

class TORSIM_API Shape : public PluginObject {
 public:
  static constexpr PluginKind kKind = PluginKind::Shape;

  /// The surface point nearest a point c outside the body, in the body's frame.
  struct Nearest {
    Vec3 point = Vec3::Zero();      ///< p, on the surface [m]
    Vec3 normal = Vec3::UnitX();    ///< n, the outward unit normal at p [1]
    Mat3 curvature = Mat3::Zero();  ///< S = ∂n/∂p along the surface (S n = 0) [1/m]
    double distance = 0;            ///< h = nᵀ(c − p) [m]
  };

  /// What the viewer draws: a primitive of these half-extents along the body's
  /// axes ("box": half-edges; "ellipsoid": semi-axes, a sphere's all equal;
  /// "cylinder": radius, radius, half-height, its axis along z; "cylinder-y"
  /// and "cylinder-x": its axis along y or x, the half-height on that axis).
  struct View {
    std::string primitive = "box";
    Vec3 half_extent = Vec3::Constant(0.024);
  };

  /// Must not allocate: it is called in the right-hand side.
  Nearest nearest(const Vec3& c) const { return do_nearest(c); }
  Vec3 inertia(double mass) const { return do_inertia(mass); }
  double support(const Vec3& u) const { return do_support(u); }
  bool flat_faces() const { return do_flat_faces(); }
  View view() const { return do_view(); }

 private:
  PluginKind do_kind() const final { return kKind; }
  virtual Nearest do_nearest(const Vec3& c) const = 0;
  virtual Vec3 do_inertia(double mass) const = 0;
  virtual double do_support(const Vec3& u) const = 0;
  virtual View do_view() const = 0;
  virtual bool do_flat_faces() const { return false; }
};

}  // namespace torsim
