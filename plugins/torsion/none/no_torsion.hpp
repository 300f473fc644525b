// Torsion model `none`: no torsional interaction at all (no torque, no
// state, no energy). The baseline against which the others are measured.
// With a slipping patch there is no strain for it to relieve (SlipCoupling::None).
#pragma once

#include <vector>

#include "torsim/params.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim::plugins {

class NoTorsion final : public TorsionModel {
 public:
  explicit NoTorsion(const ParamSet&) {}
  static std::vector<ParamSpec> params() { return {}; }

 private:
  Result do_evaluate(const ContactState&, StateIn, StateOut) const override { return {}; }
  SlipCoupling do_slip_coupling() const override { return SlipCoupling::None; }
};

}  // namespace torsim::plugins
