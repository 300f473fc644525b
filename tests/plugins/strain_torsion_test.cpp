// Torsion models paper and paper-consistent: Eqs. (9)-(13), and the test kit.
#include <gtest/gtest.h>

#include "support/support.hpp"
#include "torsim/testing/model_checks.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim {
namespace {

std::shared_ptr<TorsionModel> model(const std::string& name,
                                    const std::map<std::string, std::string>& choices = {}) {
  ParamSet p = default_params(test::registry().find(PluginKind::Torsion, name).params);
  for (const auto& [k, v] : choices) p.set(k, v);
  return test::registry().create_as<TorsionModel>(PluginKind::Torsion, name, p);
}

TEST(PaperConsistentTorsion, PassesThePluginTestKit) {
  EXPECT_TRUE(testing::check_torsion_model(*model("paper-consistent")));
  EXPECT_TRUE(testing::check_torsion_model(*model("paper-consistent", {{"area", "follow"}})));
  EXPECT_TRUE(
      testing::check_torsion_model(*model("paper-consistent", {{"k_omega_scaling", "literal"}})));
}

TEST(PaperTorsion, PassesTheKitsChecksItClaims) {
  // It claims passivity, not energy consistency (torsim/claims.hpp).
  EXPECT_FALSE(model("paper")->claims().conservative);
  EXPECT_TRUE(testing::check_torsion_model(*model("paper")));
}

TEST(PaperTorsion, TheKitDetectsThatItsFingerTermIsNotTheGradientOfTheStrain) {
  // Eq. (11)'s ΔJ_ω term: the energy check, asked for, must fail on it.
  testing::KitOptions o;
  o.only = {"energy_balance"};
  EXPECT_FALSE(testing::check_torsion_model(*model("paper"), o));
}

TEST(PaperTorsion, StrainStateIntegratesTheRelativeAngularVelocity) {
  ContactState c;
  c.radius = 0.015;
  c.penetration = c.penetration0 = 1.58e-3;
  c.omega_object = Vec3(0.1, 0.2, 0.3);
  c.omega_tip = Vec3(-0.1, 0.0, 0.5);
  const double z[3] = {0.01, -0.02, 0.03};
  double zd[3];
  const auto r = model("paper")->evaluate(c, z, zd);
  EXPECT_DOUBLE_EQ(zd[0], 0.2);
  EXPECT_DOUBLE_EQ(zd[1], 0.2);
  EXPECT_DOUBLE_EQ(zd[2], -0.2);
  const double area = ContactState::area(0.015, 1.58e-3);
  const double k = 100 * area, b = 30 * area;
  EXPECT_NEAR(r.energy, 0.5 * k * (0.01 * 0.01 + 0.02 * 0.02 + 0.03 * 0.03), 1e-18);
  // Eq. (13): τ = −k s − b (ω − J_ω q̇).
  EXPECT_LT((r.object_torque - (-k * Vec3(0.01, -0.02, 0.03) - b * Vec3(0.2, 0.2, -0.2))).norm(),
            1e-15);
}

TEST(PaperTorsion, FingerFeelsNoStrainUntilItsTorsionAxisTurns) {
  // ΔJ_ω = J_ω(t) − J_ω(0) = 0 at the initial posture.
  ContactState c;
  c.radius = 0.015;
  c.penetration = c.penetration0 = 1.58e-3;
  c.J_omega = c.J_omega0 = omega_jacobian(Vec3(2.1, -1.6, 0));
  const double z[3] = {0.1, 0.2, 0.3};
  double zd[3];
  EXPECT_LT(model("paper")->evaluate(c, z, zd).finger_torque.norm(), 1e-15);
  EXPECT_GT(model("paper-consistent")->evaluate(c, z, zd).finger_torque.norm(), 1e-4);
}

TEST(StrainTorsion, ASlippingPatchRelievesTheStrainItCarries) {
  for (const char* name : {"paper", "paper-consistent", "spin-only"}) {
    EXPECT_TRUE(testing::check_torsion_slip(*model(name))) << name;
    EXPECT_TRUE(testing::check_torsion_slip(*model(name, {{"area", "follow"}}))) << name;
  }
}

TEST(TorsionModels, ThosePatchFrictionLawsCannotMeetASlippingPatch) {
  for (const char* name : {"coulomb-patch", "lugre-spin", "viscous"})
    EXPECT_EQ(model(name)->slip_coupling(), TorsionModel::SlipCoupling::PatchLaw) << name;
  EXPECT_EQ(model("none")->slip_coupling(), TorsionModel::SlipCoupling::None);
}

}  // namespace
}  // namespace torsim
