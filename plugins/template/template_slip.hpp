// Tangential model `template-slip`: the template to copy for a friction model.
//
// A bristle (Dahl/LuGre-type) patch that slides in the face plane; two states
// per contact, the bristle deflection z = (z_Y, z_Z) [m] along the Pfaffian rows:
//   ż = v − (k |v| / F_max) z,   F_max = μ f_i       (|k z| tends to F_max while sliding)
//   F_t = k z + b v                                (force on the rows [N]; the
//                                                   bodies feel −A_iᵀ F_t)
//   energy k |z|²/2,  dissipation (k² |v| / F_max) |z|² + b |v|² ≥ 0
// v = A_i v (ContactState::slip_velocity), μ from contact.friction. It does not
// slip in rotation (σ = 0): the torsion model's strain is carried whole,
// W = M_e + b ω_rel (Result::carry_strain), its dampers' power (W − M_e)·ω_rel booked.
// A model that slips in rotation too returns σ and books W·σ in its
// dissipation (see plugins/tangential/elasto_plastic in torsim's source).
//
// Parameters
//   k  [N/m]    bristle stiffness
//   b  [N·s/m]  viscous shear damping
#pragma once

#include <torsim/params.hpp>
#include <torsim/tangential_model.hpp>
#include <vector>

namespace my_lab {

class TemplateSlip final : public torsim::TangentialModel {
 public:
  explicit TemplateSlip(const torsim::ParamSet& p);
  static std::vector<torsim::ParamSpec> params();

 private:
  int do_state_size() const override { return 2; }  // z_Y, z_Z, integrated by the core
  /// Start preloaded with the rolling force that holds the object at t = 0.
  void do_initial_state(const torsim::ContactState& c, torsim::StateOut z) const override {
    z[0] = c.initial_force(0) / k_;
    z[1] = c.initial_force(1) / k_;
  }
  Result do_evaluate(const torsim::ContactState& c, torsim::StateIn z,
                     torsim::StateOut zdot) const override;

  double k_, b_;
};

}  // namespace my_lab
