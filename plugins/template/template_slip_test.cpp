// The torsim test kit on this model: passivity and the energy balance
// F_t.v + M_s sigma = dE/dt + D, state derivatives, no NaN.
#include "template_slip.hpp"

#include <gtest/gtest.h>

#include <torsim/testing/model_checks.hpp>

TEST(TemplateSlip, PassesTheTorsimModelChecks) {
  const my_lab::TemplateSlip m(torsim::default_params(my_lab::TemplateSlip::params()));
  EXPECT_TRUE(torsim::testing::check_tangential_model(m));
}
