// Finger kinematics and inertia against finite differences and an
// independent link-by-link kinetic energy.
#include "torsim/kinematics.hpp"

#include <gtest/gtest.h>

#include <random>

namespace torsim {
namespace {

const HandParams P;
const FingerInertia IN = FingerInertia::from(P);

Vec3 random_vec(std::mt19937& g, double s) {
  std::uniform_real_distribution<double> u(-s, s);
  return Vec3(u(g), u(g), u(g));
}

FingerKinematics kin(const Vec3& q, const Vec3& qd) {
  FingerKinematics k;
  finger_kinematics(P, IN, P.base[0], q, qd, k);
  return k;
}

/// Orientation of the fingertip link: about z by a = q1 + q2, then about its own axis by q3.
Mat3 tip_rotation(const Vec3& q) {
  return (Eigen::AngleAxisd(q(0) + q(1), Vec3::UnitZ()) * Eigen::AngleAxisd(q(2), Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 vee(const Mat3& W) {
  return Vec3(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1)) / 2;
}

class KinematicsTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(KinematicsTest, TipJacobianMatchesFiniteDifference) {
  std::mt19937 g(GetParam());
  const Vec3 q = Vec3(2.1, -1.6, 0) + random_vec(g, 0.5), qd = random_vec(g, 1);
  const double h = 1e-6;
  const Vec3 fd = (kin(q + h * qd, qd).tip - kin(q - h * qd, qd).tip) / (2 * h);
  EXPECT_LT((kin(q, qd).J0 * qd - fd).norm(), 1e-9);
}

TEST_P(KinematicsTest, OmegaJacobianIsTheTipLinkAngularVelocity) {
  std::mt19937 g(GetParam());
  const Vec3 q = Vec3(1.0, 1.6, 0.3) + random_vec(g, 0.5), qd = random_vec(g, 1);
  const double h = 1e-6;
  const Mat3 Rd = (tip_rotation(q + h * qd) - tip_rotation(q - h * qd)) / (2 * h);
  const Vec3 w = vee(Rd * tip_rotation(q).transpose());
  EXPECT_LT((omega_jacobian(q) * qd - w).norm(), 1e-8);
  EXPECT_LT((kin(q, qd).omega - w).norm(), 1e-8);
}

TEST_P(KinematicsTest, VelocityProductTermsMatchFiniteDifference) {
  std::mt19937 g(GetParam());
  const Vec3 q = Vec3(2.1, -1.6, 0.2) + random_vec(g, 0.5), qd = random_vec(g, 1);
  const double h = 1e-6;
  const Vec3 fd_tip = (kin(q + h * qd, qd).J0 - kin(q - h * qd, qd).J0) / (2 * h) * qd;
  const Vec3 fd_w = (kin(q + h * qd, qd).Jw - kin(q - h * qd, qd).Jw) / (2 * h) * qd;
  EXPECT_LT((kin(q, qd).tip_bias - fd_tip).norm(), 1e-8);
  EXPECT_LT((kin(q, qd).omega_bias - fd_w).norm(), 1e-8);
}

/// Kinetic energy summed link by link (rods about z, link 3 spinning about its axis).
double link_energy(const Vec3& q, const Vec3& qd) {
  const double l1 = P.link_length[0], l2 = P.link_length[1], l3 = P.link_length[2];
  const double m1 = P.link_mass[0], m2 = P.link_mass[1], m3 = P.link_mass[2];
  auto e = [](double p) { return Vec3(std::cos(p), std::sin(p), 0); };
  auto centres = [&](const Vec3& qq) {
    const double a = qq(0) + qq(1);
    return std::array<Vec3, 3>{0.5 * l1 * e(qq(0)), l1 * e(qq(0)) + 0.5 * l2 * e(a),
                               l1 * e(qq(0)) + (l2 + 0.5 * l3) * e(a)};
  };
  const double h = 1e-6;
  const auto cp = centres(q + h * qd), cm = centres(q - h * qd);
  const double m[3] = {m1, m2, m3}, l[3] = {l1, l2, l3};
  const double wz[3] = {qd(0), qd(0) + qd(1), qd(0) + qd(1)};
  double E = 0;
  for (int k = 0; k < 3; ++k) {
    const Vec3 v = (cp[k] - cm[k]) / (2 * h);
    E += 0.5 * m[k] * v.squaredNorm() + 0.5 * m[k] * l[k] * l[k] / 12 * wz[k] * wz[k];
  }
  return E + 0.5 * (0.5 * m3 * P.tip_radius * P.tip_radius) * qd(2) * qd(2);
}

TEST_P(KinematicsTest, InertiaMatrixGivesTheLinksKineticEnergy) {
  std::mt19937 g(GetParam());
  const Vec3 q = Vec3(2.1, -1.6, 0.2) + random_vec(g, 1), qd = random_vec(g, 2);
  const FingerKinematics k = kin(q, qd);
  EXPECT_NEAR(finger_kinetic_energy(k, qd), link_energy(q, qd), 1e-10);
  EXPECT_TRUE(k.H.isApprox(k.H.transpose()));
}

TEST_P(KinematicsTest, CoriolisIsHdotQdotMinusHalfEnergyGradient) {
  // Lagrange: (½Ḣ + S)q̇ = Ḣ q̇ − ½ ∂(q̇ᵀ H q̇)/∂q.
  std::mt19937 g(GetParam());
  const Vec3 q = Vec3(2.1, -1.6, 0.2) + random_vec(g, 1), qd = random_vec(g, 2);
  const double h = 1e-6;
  const Vec3 Hdot_qd = (kin(q + h * qd, qd).H - kin(q - h * qd, qd).H) / (2 * h) * qd;
  Vec3 grad;
  for (int j = 0; j < 3; ++j) {
    const Vec3 dq = h * Vec3::Unit(j);
    grad(j) =
        (finger_kinetic_energy(kin(q + dq, qd), qd) - finger_kinetic_energy(kin(q - dq, qd), qd)) /
        (2 * h);
  }
  EXPECT_LT((kin(q, qd).coriolis - (Hdot_qd - grad)).norm(), 1e-8);
}

INSTANTIATE_TEST_SUITE_P(RandomStates, KinematicsTest, ::testing::Range(1u, 6u));

TEST(FingerIk, ReachesTheTargetOnTheRequestedElbowBranch) {
  for (double elbow : {-1.0, 1.0}) {
    const Vec3 target(0.0274, 0.085, 0);
    const Eigen::Vector2d q = finger_ik(P, P.base[0], target, elbow);
    EXPECT_LT((kin(Vec3(q(0), q(1), 0), Vec3::Zero()).tip - target).norm(), 1e-14);
    EXPECT_GT(q(1) * elbow, 0);
  }
}

TEST(FingerIk, OutOfReachIsAnErrorThatSaysSo) {
  try {
    finger_ik(P, P.base[0], Vec3(0.5, 0.5, 0), 1);
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("cannot reach"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace torsim
