// Torsion models `paper`, `paper-consistent` and `spin-only`: the elastic
// strain potential of Tahara et al., Eqs. (9)–(13), and its restriction to
// the spin about the contact normal.
//
// State per contact: the strain s_i = Ω_obj − Ω_qi ∈ R³ [rad], ṡ_i = ω − J_ωi q̇_i
// (Ω_obj = ∫ω dt and Ω_qi = ∫J_ωi q̇_i dt enter the model only through their
// difference).
//   K_ωi = k_ω/2 ‖s_i‖²                       Eq. (9), stored energy
//   T_ωi = b_ω/2 ‖ω − J_ωi q̇_i‖²              Eq. (10), dissipation 2 T_ωi
//   object:  τ = −k_ω s_i − b_ω (ω − J_ωi q̇_i)                       Eq. (13)
//   finger (paper):      k_ω ΔJ_ωiᵀ s_i + b_ω J_ωiᵀ (ω − J_ωi q̇_i)   Eq. (11)
//   finger (consistent): k_ω  J_ωiᵀ s_i + b_ω J_ωiᵀ (ω − J_ωi q̇_i)
// with ΔJ_ωi = J_ωi(t) − J_ωi(0). Only the consistent variant is the gradient
// of K_ωi; the paper's pair does work k_ω s_iᵀ(J_ωi(0) q̇_i) that no energy
// accounts for (docs/model.md §3), which the energy audit reports.
//
// spin-only (docs/model.md §3): one state φ_i, φ̇_i = r_Xᵀ(ω − J_ωi q̇_i); the same
// k_ω and b_ω on that component alone: τ = −(k_ω φ_i + b_ω φ̇_i) r_X on the
// object and J_ωiᵀ(k_ω φ_i + b_ω φ̇_i) r_X on the finger. It does not resist
// rolling (a relative rotation about r_Y or r_Z).
//
// Parameters
//   k_omega          torsional stiffness: [N·m/rad] when literal (Table I: 100);
//                    with area-scaled, a coefficient [N/(m·rad)] times the
//                    contact area π(2 r Δr − Δr²) [m²]
//   k_omega_scaling  literal | area-scaled (docs/model.md §3: area-scaled reproduces the paper)
//   area             frozen (area at Δr(0)) | follow (area at Δr(t); then ∂K_ωi/∂Δr_i
//                    is applied as an extra normal force so the energy balance closes)
//   b_omega          damping coefficient [N·m·s/(rad·m²)] times the contact area
//                    at Δr(t) (Table I: 30)
//
// With a slipping patch (a compliant tangential model, docs/model.md §8) the strain
// is in series with the patch: a patch slip at rate σ (a 3-vector) relieves it,
//   ṡ_i = ω − J_ωi q̇_i − σ   (spin-only: φ̇_i = r_Xᵀ(ω − J_ωi q̇_i − σ)),
// the strain's elastic moment M_e = k_ω s_i (spin-only: k_ω φ_i r_X), of
// stiffness k_ω, and its damper b_ω, on the strain's rate, are what the patch
// carries, and the patch transmits them to the bodies (the torques below are
// the rolling contact's). With `rolling` nothing slips (σ = 0) and the model
// is the paper's.
#pragma once

#include <vector>

#include "torsim/params.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim::plugins {

class StrainTorsion : public TorsionModel {
 public:
  static std::vector<ParamSpec> params();

 protected:
  enum class Coupling { PaperDeltaJ, Consistent, SpinOnly };
  StrainTorsion(const ParamSet& p, Coupling coupling);

 private:
  int do_state_size() const override { return coupling_ == Coupling::SpinOnly ? 1 : 3; }
  void do_initial_state(const ContactState&, StateOut z) const override;
  Result do_evaluate(const ContactState& c, StateIn z, StateOut zdot) const override;
  SlipCoupling do_slip_coupling() const override { return SlipCoupling::Strain; }
  PatchStrain do_patch_strain(const ContactState& c, StateIn z) const override;
  void do_relieve(const ContactState& c, StateIn z, const Vec3& sigma,
                  StateOut zdot) const override;
  /// k of K = k/2 ‖s‖² at this contact [N·m/rad].
  double stiffness(const ContactState& c) const;

  Coupling coupling_;
  double k_omega_, b_omega_;
  bool area_scaled_, lubkin_, follow_;
};

/// Eqs. (9)–(13) as printed (ΔJ_ω on the finger side).
class PaperTorsion final : public StrainTorsion {
 public:
  explicit PaperTorsion(const ParamSet& p) : StrainTorsion(p, Coupling::PaperDeltaJ) {}

 private:
  // Eq. (11)'s ΔJ_ω finger term is not the gradient of the strain energy
  // (docs/model.md): the energy balance does not hold; D ≥ 0 does.
  ModelClaims do_claims() const override { return {.passive = true, .conservative = false}; }
};

/// The same potential with J_ω on the finger side: the gradient of K_ωi.
class PaperConsistentTorsion final : public StrainTorsion {
 public:
  explicit PaperConsistentTorsion(const ParamSet& p) : StrainTorsion(p, Coupling::Consistent) {}
};

/// The strain and damping of the spin about the contact normal only.
class SpinOnlyTorsion final : public StrainTorsion {
 public:
  explicit SpinOnlyTorsion(const ParamSet& p) : StrainTorsion(p, Coupling::SpinOnly) {}
};

}  // namespace torsim::plugins
