// The torsim test kit on the Dahl model: every check it claims, at the
// states the paper scenario reaches, past the bristle's edge and at random.
#include "dahl_spin.hpp"

#include <gtest/gtest.h>

#include <torsim/testing/model_checks.hpp>

TEST(DahlSpin, PassesTheTorsimModelChecks) {
  const my_lab::DahlSpin m(torsim::default_params(my_lab::DahlSpin::params()));
  EXPECT_TRUE(torsim::testing::check_torsion_model(m));
}

TEST(DahlSpin, IsPassivePastItsEdgeAtEverySeed) {
  // The check alone, at a few seeds (the edges are probed at every seed).
  const my_lab::DahlSpin m(torsim::default_params(my_lab::DahlSpin::params()));
  for (unsigned seed = 1; seed <= 5; ++seed) {
    torsim::testing::KitOptions o;
    o.seed = seed;
    o.only = {"passivity"};
    EXPECT_TRUE(torsim::testing::check_torsion_model(m, o)) << "seed " << seed;
  }
}
