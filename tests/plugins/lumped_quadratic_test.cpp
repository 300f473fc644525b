// Normal model lumped-quadratic: Eq. (8), and the plugin test kit.
#include <gtest/gtest.h>

#include "support/support.hpp"
#include "torsim/normal_model.hpp"
#include "torsim/testing/model_checks.hpp"

namespace torsim {
namespace {

std::shared_ptr<NormalModel> model() {
  return test::registry().create_as<NormalModel>(
      PluginKind::Normal, "lumped-quadratic",
      default_params(test::registry().find(PluginKind::Normal, "lumped-quadratic").params));
}

TEST(LumpedQuadratic, PassesThePluginTestKit) {
  EXPECT_TRUE(testing::check_normal_model(*model()));
}

TEST(LumpedQuadratic, IsEquationEightWithTheAreaDependentViscosity) {
  ContactState c;
  c.radius = 0.015;
  c.penetration = 1.5e-3;
  c.penetration_rate = 0.02;
  const auto r = model()->evaluate(c, {}, {});
  const double area = 3.14159265358979323846 * (2 * 0.015 * 1.5e-3 - 1.5e-3 * 1.5e-3);
  EXPECT_DOUBLE_EQ(r.force, 2.0e5 * 1.5e-3 * 1.5e-3 + 1000 * area * 0.02);
  EXPECT_DOUBLE_EQ(r.energy, 2.0e5 * std::pow(1.5e-3, 3) / 3);
}

TEST(LumpedQuadratic, EquilibriumPenetrationAtTheGraspForceIsSqrtOfFdOverKf) {
  const Simulation sim = test::simulation("configs/paper-reference.yaml");
  std::array<ContactGeometry, 2> g;
  sim.hand->contacts(sim.y0, g);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(g[i].penetration, std::sqrt(0.5 / 2.0e5), 1e-12);
}

}  // namespace
}  // namespace torsim
