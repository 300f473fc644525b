// Controllers `paper`, `paper-no-torsion` and `oracle`: the external-
// sensorless manipulation controller of Tahara et al., Eqs. (14)–(17), from
// joint data only, and two variants for comparison.
//
//   x̃ = (x_01 + x_02)/2,  θ̃ = atan2(y_02 − y_01, x_02 − x_01),  Δx_0 = x_01 − x_02   Eq. (14)
//   u_si  = (−1)^i f_d/‖Δx_0‖ J_0iᵀ Δx_0                 (−∇ of f_d ‖Δx_0‖)        Eq. (15)
//   u_x̃i  = −J_0iᵀ (K_px Δx̃ + K_vx dx̃/dt)              (−∇ of Δx̃ᵀ K_px Δx̃)
//   u_θ̃i  = −K_pθ Δθ̃ J_0iᵀ ∂θ̃/∂x_0i                     (−∇ of K_pθ Δθ̃²/2)
//   u_αi  = −K_pα (α_i − α_di),  α_i = (0, 0, q_i3)
//   u_i   = −C_i q̇_i + u_si + u_x̃i + u_θ̃i + u_αi                                 Eq. (17)
// The u_θ̃ term is the gradient form (docs/model.md §5): with J_θi as printed,
// Eq. (15)'s u_θ̃ is positive feedback; the magnitude K_pθ|Δθ̃|/‖Δx_0‖ is the
// paper's. Potential V = f_d‖Δx_0‖ + Δx̃ᵀK_pxΔx̃ + K_pθΔθ̃²/2 + Σ K_pα Δq_i3²/2;
// dissipation Σ q̇ᵀC q̇ + 2 dx̃ᵀK_vx dx̃.
//
// Parameters (Table I)
//   kp_x, kp_y  [N/m]        K_px = diag(kp_x, kp_y, 0)   (200, 200)
//   kv_x, kv_y  [N·s/m]      K_vx = diag(kv_x, kv_y, 0)   (200, 200)
//   kp_theta    [N·m/rad]    K_pθ                          (10)
//   kp_alpha    [N·m/rad]    K_pα = diag(0, 0, kp_alpha)   (0.1)
//   c_1, c_2, c_3 [N·m·s/rad] C_i = diag(c_1, c_2, c_3)    (0.001, 0.001, 0.02)
#pragma once

#include <vector>

#include "torsim/controller.hpp"
#include "torsim/params.hpp"

namespace torsim::plugins {

/// The shared law; the plugins below choose its variant.
class PaperLaw : public Controller {
 public:
  static std::vector<ParamSpec> params();

 protected:
  enum class Variant { Paper, NoTorsion, Oracle };
  PaperLaw(const ParamSet& p, Variant v);

 private:
  Result do_evaluate(const std::array<FingerSense, 2>& f, const Setpoint& sp,
                     const ObjectSense* object) const override;
  bool do_uses_object_sensing() const override { return variant_ == Variant::Oracle; }
  Variant variant_;
  Vec3 kp_, kv_, c_;
  double kp_theta_, kp_alpha_;
};

/// `paper`: Eqs. (14)-(17).
class PaperController final : public PaperLaw {
 public:
  explicit PaperController(const ParamSet& p) : PaperLaw(p, Variant::Paper) {}
};

/// `paper-no-torsion`: the same without u_α (and without its K_pα
/// parameter): what the torsional fingertip control adds, measured.
class PaperNoTorsionController final : public PaperLaw {
 public:
  explicit PaperNoTorsionController(const ParamSet& p) : PaperLaw(p, Variant::NoTorsion) {}
  static std::vector<ParamSpec> params();
};

/// `oracle`: the same structure driven by the true object state (external
/// sensing, which the paper's controller does without): x̃ → x, dx̃/dt → ẋ,
/// θ̃ → the object's yaw atan2(r_X,y, r_X,x). Only the grasp and torsion
/// terms are potentials of q, so the energy audit does not close with it.
// Its default K_vx is 20 N·s/m, not the paper's 200: on the sensed velocity
// of the 2 g cube, behind the compliant contacts, 200 N·s/m makes the loop
// unstable (the cube is lost 0.2 s into the paper scenario).
class OracleController final : public PaperLaw {
 public:
  explicit OracleController(const ParamSet& p) : PaperLaw(p, Variant::Oracle) {}
  static std::vector<ParamSpec> params();

 private:
  // Not a potential law of q (see above); its damping is still passive.
  ModelClaims do_claims() const override { return {.passive = true, .conservative = false}; }
};

}  // namespace torsim::plugins
