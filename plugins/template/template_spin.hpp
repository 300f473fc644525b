// Torsion model `template-spin`: the template to copy for a new model.
//
// A spin spring-damper about the contact normal r_X. One state per contact,
// the spin strain φ [rad]:
//   φ̇ = r_Xᵀ (ω − J_ωi q̇_i)                 (relative spin about the normal)
//   M = k φ + b φ̇                            (spin torque [N·m])
//   object: τ = −M r_X,   finger: J_ωiᵀ M r_X  (equal and opposite)
//   energy k φ²/2,  dissipation b φ̇²
//
// Parameters
//   k  [N·m/rad]    spin stiffness
//   b  [N·m·s/rad]  spin damping
//
// To make your own: copy this folder, rename the class, the files and the
// plugin name in register.cpp, change the law in do_evaluate(), declare your
// parameters in params(), and run the test (docs/writing-plugins.md).
#pragma once

#include <torsim/params.hpp>
#include <torsim/torsion_model.hpp>
#include <vector>

namespace my_lab {

class TemplateSpin final : public torsim::TorsionModel {
 public:
  /// The core hands the validated parameters (defaults filled in).
  explicit TemplateSpin(const torsim::ParamSet& p);
  /// Name, type, unit, default, valid range and one sentence each.
  static std::vector<torsim::ParamSpec> params();

 private:
  int do_state_size() const override { return 1; }  // φ, integrated by the core
  void do_initial_state(const torsim::ContactState&, torsim::StateOut z) const override {
    z[0] = 0;
  }
  Result do_evaluate(const torsim::ContactState& c, torsim::StateIn z,
                     torsim::StateOut zdot) const override;

  double k_, b_;
};

}  // namespace my_lab
