// The torsim test kit on this model: energy consistency, dissipation,
// state derivatives, no NaN over a range of contacts.
#include "template_spin.hpp"

#include <gtest/gtest.h>

#include <torsim/testing/model_checks.hpp>

TEST(TemplateSpin, PassesTheTorsimModelChecks) {
  const my_lab::TemplateSpin m(torsim::default_params(my_lab::TemplateSpin::params()));
  EXPECT_TRUE(torsim::testing::check_torsion_model(m));
}
