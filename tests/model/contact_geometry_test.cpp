// Contact geometry: Δr and its gradient, the Pfaffian rows as the no-slip
// condition of the material points, and Ȧv, all against finite differences,
// on the cube's faces and on every shape (curved ones: the nearest point and
// Montana's kinematics, contact_geometry.hpp).
#include "torsim/contact_geometry.hpp"

#include <gtest/gtest.h>

#include "support/support.hpp"

namespace torsim {
namespace {

Mat3 tip_rotation(const Vec3& q) {
  return (Eigen::AngleAxisd(q(0) + q(1), Vec3::UnitZ()) * Eigen::AngleAxisd(q(2), Vec3::UnitX()))
      .toRotationMatrix();
}

Mat3 rotation(const Eigen::VectorXd& y) {
  return Eigen::Quaterniond(y(9), y(10), y(11), y(12)).normalized().toRotationMatrix();
}

/// Moves the configuration of y along the velocity v = (q̇, ẋ, ω) for time h.
Eigen::VectorXd advance(const Eigen::VectorXd& y, const Vec12& v, double h) {
  Eigen::VectorXd z = y;
  z.segment<6>(0) += h * v.head<6>();
  z.segment<3>(6) += h * v.segment<3>(6);
  const Vec3 w = v.segment<3>(9);
  Eigen::Quaterniond q(y(9), y(10), y(11), y(12));
  if (w.norm() > 0) q = Eigen::Quaterniond(Eigen::AngleAxisd(h * w.norm(), w.normalized())) * q;
  z.segment<4>(9) << q.w(), q.x(), q.y(), q.z();
  return z;
}

struct Case {
  const char* name;
  const char* shape;  ///< an object.shape override ("": the cube)
  unsigned seed;
};
std::ostream& operator<<(std::ostream& o, const Case& c) { return o << c.name << "_" << c.seed; }

class ContactGeometryTest : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    const Case& c = GetParam();
    sim_ = *c.shape ? test::simulation("configs/paper-reference.yaml",
                                       {std::string("object.shape=") + c.shape})
                    : test::simulation("configs/paper-reference.yaml");
    y_ = test::moving_state(sim_, c.seed);
  }
  std::array<ContactGeometry, 2> geometry(const Eigen::VectorXd& y) const {
    std::array<ContactGeometry, 2> g;
    sim_.hand->contacts(y, g);
    return g;
  }
  Vec3 tip(const Eigen::VectorXd& y, int i) const {
    FingerKinematics k;
    const HandParams& p = sim_.hand->params();
    finger_kinematics(p, FingerInertia::from(p), p.base[i], y.segment<3>(3 * i), Vec3::Zero(), k);
    return k.tip;
  }
  /// Velocity of the object's and the fingertip's material points at the contact
  /// point, by finite differences of the rigid motions along v.
  Vec3 relative_material_velocity(int i, const Vec12& v) const {
    const auto g = geometry(y_);
    const Vec3 p = g[i].point, x = y_.segment<3>(6);
    const Vec3 Po = rotation(y_).transpose() * (p - x);
    const Vec3 Pf = tip_rotation(y_.segment<3>(3 * i)).transpose() * (p - tip(y_, i));
    const double h = 1e-7;
    auto po = [&](const Eigen::VectorXd& z) { return Vec3(z.segment<3>(6) + rotation(z) * Po); };
    auto pf = [&](const Eigen::VectorXd& z) {
      return Vec3(tip(z, i) + tip_rotation(z.segment<3>(3 * i)) * Pf);
    };
    const Eigen::VectorXd yp = advance(y_, v, h), ym = advance(y_, v, -h);
    return ((po(yp) - po(ym)) - (pf(yp) - pf(ym))) / (2 * h);
  }
  Simulation sim_;
  Eigen::VectorXd y_;
};

TEST_P(ContactGeometryTest, PenetrationGradientMatchesFiniteDifference) {
  const auto g = geometry(y_);
  const Vec12 v = y_.segment<12>(StateLayout::v);
  const double h = 1e-7;
  for (int i = 0; i < 2; ++i) {
    const double fd =
        (geometry(advance(y_, v, h))[i].penetration - geometry(advance(y_, v, -h))[i].penetration) /
        (2 * h);
    EXPECT_NEAR(g[i].grad_penetration.dot(v), fd, 1e-8);
    EXPECT_NEAR(g[i].penetration_rate, fd, 1e-8);
  }
}

TEST_P(ContactGeometryTest, EveryPfaffianEntryIsTheNoSlipVelocity) {
  // Row Y = −s t_Yᵀ v_rel, row Z = s t_Zᵀ v_rel for each unit velocity e_k
  // (t_Y, t_Z = r_Y, r_Z on the cube's faces).
  const auto g = geometry(y_);
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 12; ++k) {
      const Vec12 e = Vec12::Unit(k);
      const Vec3 vr = relative_material_velocity(i, e);
      EXPECT_NEAR(g[i].row_y(k), -g[i].side * g[i].tangent_y.dot(vr), 1e-7)
          << "finger " << i + 1 << " col " << k;
      EXPECT_NEAR(g[i].row_z(k), g[i].side * g[i].tangent_z.dot(vr), 1e-7)
          << "finger " << i + 1 << " col " << k;
    }
  }
}

TEST_P(ContactGeometryTest, TheContactPointIsTheShapesNearestPointWithTheFrameOnItsNormal) {
  // p_i lies on the surface at the tip centre minus ρ along the outward normal;
  // N_i = s_i n with t_Y, t_Z completing a right-handed orthonormal frame.
  const auto g = geometry(y_);
  const Shape& shape = *sim_.plugins.get<const Shape>();
  const Mat3 R = rotation(y_);
  const Vec3 x = y_.segment<3>(6);
  for (int i = 0; i < 2; ++i) {
    const Shape::Nearest sn = shape.nearest(R.transpose() * (tip(y_, i) - x));
    EXPECT_LT((g[i].point - (x + R * sn.point)).norm(), 1e-15) << "finger " << i + 1;
    EXPECT_NEAR(g[i].rho, sn.distance, 1e-15);
    EXPECT_LT((g[i].normal - g[i].side * R * sn.normal).norm(), 1e-12);
    const Mat3 F = (Mat3() << g[i].normal, g[i].tangent_y, g[i].tangent_z).finished();
    EXPECT_LT((F.transpose() * F - Mat3::Identity()).norm(), 1e-12);
    EXPECT_NEAR(F.determinant(), 1, 1e-12);
  }
}

TEST_P(ContactGeometryTest, RowsEqualThePapersEquationFiveWithTheZOmegaTypoCorrected) {
  if (*GetParam().shape) GTEST_SKIP() << "the paper's Eq. (5) is the cube's";
  const auto g = geometry(y_);
  const Mat3 R = rotation(y_);
  const Vec3 rY = R.col(1), rZ = R.col(2), x = y_.segment<3>(6);
  auto skew = [](const Vec3& a) {
    Mat3 m;
    m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
    return m;
  };
  for (int i = 0; i < 2; ++i) {
    const double s = g[i].side, rho = g[i].rho;
    FingerKinematics k;
    const HandParams& p = sim_.hand->params();
    finger_kinematics(p, FingerInertia::from(p), p.base[i], y_.segment<3>(3 * i), Vec3::Zero(), k);
    const Vec3 d = x - k.tip;
    const Eigen::RowVector3d Yq = -rho * rZ.transpose() * k.Jw + s * rY.transpose() * k.J0;
    const Eigen::RowVector3d Zq = -rho * rY.transpose() * k.Jw - s * rZ.transpose() * k.J0;
    const Eigen::RowVector3d Yw = rho * rZ.transpose() + s * d.transpose() * skew(rY);
    const Eigen::RowVector3d Zw = rho * rY.transpose() - s * d.transpose() * skew(rZ);
    EXPECT_LT((g[i].row_y.segment<3>(3 * i) - Yq).norm(), 1e-12);
    EXPECT_LT((g[i].row_z.segment<3>(3 * i) - Zq).norm(), 1e-12);
    EXPECT_LT((g[i].row_y.segment<3>(6) - (-s * rY.transpose())).norm(), 1e-12);
    EXPECT_LT((g[i].row_z.segment<3>(6) - (s * rZ.transpose())).norm(), 1e-12);
    EXPECT_LT((g[i].row_y.segment<3>(9) - Yw).norm(), 1e-12);
    EXPECT_LT((g[i].row_z.segment<3>(9) - Zw).norm(), 1e-12);
    // As printed, Z_ωi has ρ r_Zᵀ: it is not the no-slip velocity.
    const Eigen::RowVector3d Zw_printed = rho * rZ.transpose() - s * d.transpose() * skew(rZ);
    EXPECT_GT((g[i].row_z.segment<3>(9) - Zw_printed).norm(), 1e-3);
  }
}

TEST_P(ContactGeometryTest, AdotVMatchesFiniteDifferenceAlongTheMotion) {
  Eigen::VectorXd dy(sim_.hand->size());
  sim_.hand->derivative(sim_.initial_setpoint, y_, dy);
  const Vec12 v = y_.segment<12>(StateLayout::v);
  Eigen::Matrix<double, 4, 12> A, Ap, Am;
  Eigen::Vector4d bias, b2;
  sim_.hand->constraints(y_, A, bias);
  const double h = 1e-6;
  Eigen::VectorXd yp = y_ + h * dy, ym = y_ - h * dy;
  yp.segment<12>(StateLayout::v) = v;  // v held fixed: d/dt(A) v
  ym.segment<12>(StateLayout::v) = v;
  sim_.hand->constraints(yp, Ap, b2);
  sim_.hand->constraints(ym, Am, b2);
  const Eigen::Vector4d fd = (Ap * v - Am * v) / (2 * h);
  EXPECT_LT((bias - fd).norm(), 1e-7 * std::max(1.0, fd.norm()))
      << bias.transpose() << " vs " << fd.transpose();
}

TEST(CurvedContactGeometry, OnAFaceItIsTheFlatGeometryOfTheCube) {
  // The curved-surface law, run on a box (whose x faces are planes), gives
  // the paper's Eqs. (2), (4)–(7) and Ȧv to rounding.
  Simulation sim = test::simulation("configs/paper-reference.yaml");
  const Shape& box = *sim.plugins.get<const Shape>();
  ASSERT_TRUE(box.flat_faces());
  const HandParams& p = sim.hand->params();
  const FingerInertia in = FingerInertia::from(p);
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Eigen::VectorXd y = test::moving_state(sim, seed);
    const Mat3 R = rotation(y);
    for (int i = 0; i < 2; ++i) {
      FingerKinematics k;
      finger_kinematics(p, in, p.base[i], y.segment<3>(StateLayout::q + 3 * i),
                        y.segment<3>(StateLayout::qd + 3 * i), k);
      ContactGeometry flat, curved;
      const Vec3 x = y.segment<3>(StateLayout::x), xd = y.segment<3>(StateLayout::xd),
                 w = y.segment<3>(StateLayout::w);
      contact_geometry(i, p, R, x, xd, w, k, flat);
      contact_geometry_curved(i, p, box, R, x, xd, w, k, curved);
      SCOPED_TRACE("seed " + std::to_string(seed) + ", finger " + std::to_string(i + 1));
      EXPECT_NEAR(curved.penetration, flat.penetration, 1e-15);
      EXPECT_NEAR(curved.penetration_rate, flat.penetration_rate, 1e-14);
      EXPECT_NEAR(curved.Y, flat.Y, 1e-15);
      EXPECT_NEAR(curved.Z, flat.Z, 1e-15);
      EXPECT_LT((curved.point - flat.point).norm(), 1e-15);
      EXPECT_LT((curved.row_y - flat.row_y).norm(), 1e-14);
      EXPECT_LT((curved.row_z - flat.row_z).norm(), 1e-14);
      EXPECT_LT((curved.grad_penetration - flat.grad_penetration).norm(), 1e-14);
      EXPECT_NEAR(curved.bias_y, flat.bias_y, 1e-12 * (1 + std::abs(flat.bias_y)));
      EXPECT_NEAR(curved.bias_z, flat.bias_z, 1e-12 * (1 + std::abs(flat.bias_z)));
      EXPECT_EQ(curved.curvature, Vec3::Zero());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    RandomStates, ContactGeometryTest,
    ::testing::Values(Case{"cube", "", 1}, Case{"cube", "", 2}, Case{"cube", "", 3},
                      Case{"cube", "", 4}, Case{"cube", "", 5},
                      Case{"box", "{plugin: box, params: {x: 0.048, y: 0.036, z: 0.06}}", 1},
                      Case{"sphere", "{plugin: sphere}", 1}, Case{"sphere", "{plugin: sphere}", 2},
                      Case{"sphere", "{plugin: sphere}", 3}, Case{"cylinder", "{plugin: cylinder}", 1},
                      Case{"cylinder", "{plugin: cylinder}", 2},
                      Case{"cylinder", "{plugin: cylinder}", 3},
                      Case{"ellipsoid", "{plugin: ellipsoid}", 1},
                      Case{"ellipsoid", "{plugin: ellipsoid}", 2},
                      Case{"ellipsoid", "{plugin: ellipsoid}", 3}),
    [](const ::testing::TestParamInfo<Case>& i) {
      return std::string(i.param.name) + "_" + std::to_string(i.param.seed);
    });

}  // namespace
}  // namespace torsim
