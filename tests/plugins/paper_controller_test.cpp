// Controller paper: Eqs. (14)-(17), gradient form of u_theta, and the test kit.
#include <gtest/gtest.h>

#include "support/support.hpp"
#include "torsim/controller.hpp"
#include "torsim/testing/model_checks.hpp"

namespace torsim {
namespace {

std::shared_ptr<Controller> controller() {
  return test::registry().create_as<Controller>(
      PluginKind::Controller, "paper",
      default_params(test::registry().find(PluginKind::Controller, "paper").params));
}

Setpoint setpoint() {
  Setpoint sp;
  sp.position = Vec3(0.055, 0.095, 0);
  sp.attitude = 0.1;
  sp.torsion = {0.7, -0.7};
  sp.grasp_force = 0.5;
  return sp;
}

TEST(PaperController, PassesThePluginTestKit) {
  EXPECT_TRUE(testing::check_controller(*controller(), HandParams{}, setpoint()));
}

TEST(PaperController, AttitudeTermPullsTheVirtualAttitudeTowardsItsSetpoint) {
  // docs/model.md §5: the printed u_theta is positive feedback; ours must reduce Δθ̃.
  // Virtual work of the tip forces along ∂θ̃/∂x_0i has the sign of −Δθ̃.
  const HandParams hp;
  const FingerInertia in = FingerInertia::from(hp);
  std::array<FingerSense, 2> f;
  const Vec3 q[2] = {Vec3(2.1021, -1.6281, 0), Vec3(1.0395, 1.6281, 0)};
  for (int i = 0; i < 2; ++i) {
    FingerKinematics k;
    finger_kinematics(hp, in, hp.base[i], q[i], Vec3::Zero(), k);
    f[i] = FingerSense{q[i], Vec3::Zero(), k.tip, Vec3::Zero(), k.J0, k.Jw};
  }
  Setpoint sp;
  sp.position = 0.5 * (f[0].tip + f[1].tip);
  sp.torsion = {0, 0};
  sp.grasp_force = 0;
  sp.attitude = 0.2;  // Δθ̃ = −0.2: θ̃ must be pushed up
  const auto r = controller()->evaluate(f, sp);
  // A joint motion moving each tip along ∂θ̃/∂x_0i raises θ̃ at 2/‖d‖² rad/s and
  // leaves x̃ fixed; the joint torques must do work −K_pθ Δθ̃ dθ̃/dt > 0 on it.
  const Vec3 d = f[1].tip - f[0].tip;
  const Vec3 dtheta_dx2 = Vec3(-d.y(), d.x(), 0) / d.squaredNorm();
  double work = 0;
  for (int i = 0; i < 2; ++i) {
    const Vec3 grad = (i == 0 ? -1.0 : 1.0) * dtheta_dx2;  // ∂θ̃/∂x_0i
    const Eigen::Vector2d qd = f[i].J0.topLeftCorner<2, 2>().inverse() * grad.head<2>();
    work += r.u[i].head<2>().dot(qd);
  }
  const double dtheta = std::atan2(d.y(), d.x()) - sp.attitude;
  EXPECT_NEAR(work, -10 * dtheta * 2 / d.squaredNorm(), 1e-9 * work);
}

}  // namespace
}  // namespace torsim
