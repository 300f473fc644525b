// Object shapes (plugins/shape/, torsim/shape.hpp): each through the test
// kit (nearest point, normal, curvature and inertia against finite
// differences and a Monte Carlo integral), their analytic curvatures, a
// fingertip rolling on a sphere and a cylinder against Montana's contact
// equations integrated independently, and the paper scenario on every shape
// (no slip, the energy audit).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "support/support.hpp"
#include "torsim/contact_geometry.hpp"
#include "torsim/testing/shape_checks.hpp"

namespace torsim {
namespace {

std::shared_ptr<const Shape> make(const std::string& name,
                                  const std::map<std::string, ParamValue>& set = {}) {
  ParamSet p = default_params(test::registry().find(PluginKind::Shape, name).params);
  for (const auto& [k, v] : set) p.set(k, v);
  return test::registry().create_as<const Shape>(PluginKind::Shape, name, p);
}

TEST(Shapes, EachPassesTheShapeKit) {
  EXPECT_TRUE(testing::check_shape(*make("box")));
  EXPECT_TRUE(testing::check_shape(*make("box", {{"x", 0.048}, {"y", 0.036}, {"z", 0.06}})));
  EXPECT_TRUE(testing::check_shape(*make("sphere")));
  EXPECT_TRUE(testing::check_shape(*make("cylinder")));
  EXPECT_TRUE(testing::check_shape(*make("cylinder", {{"radius", 0.01}, {"height", 0.08}})));
  for (const char* axis : {"y", "x"})
    EXPECT_TRUE(testing::check_shape(
        *make("cylinder", {{"radius", 0.01}, {"height", 0.08}, {"axis", std::string(axis)}})))
        << "axis " << axis;
  EXPECT_TRUE(testing::check_shape(*make("ellipsoid")));
}

TEST(Shapes, TheKitFindsAWrongCurvatureAndAWrongInertia) {
  // A sphere that reports twice its curvature and a fifth too much inertia.
  class Wrong final : public Shape {
    Nearest do_nearest(const Vec3& c) const override {
      Nearest n = ball->nearest(c);
      n.curvature *= 2;
      return n;
    }
    Vec3 do_inertia(double m) const override { return 1.2 * ball->inertia(m); }
    double do_support(const Vec3& u) const override { return ball->support(u); }
    View do_view() const override { return ball->view(); }
    std::shared_ptr<const Shape> ball = make("sphere");
  } wrong;
  testing::KitOptions o;
  o.print = false;
  o.only = {"curvature"};
  EXPECT_FALSE(testing::check_shape(wrong, o));
  o.only = {"montana_kinematics"};
  EXPECT_FALSE(testing::check_shape(wrong, o));
  o.only = {"inertia"};
  EXPECT_FALSE(testing::check_shape(wrong, o));
}

TEST(Shapes, PrincipalCurvaturesAreTheKnownOnes) {
  // Sphere 1/R both ways; cylinder 1/R around, 0 along its axis; an
  // ellipsoid at the end of its a axis: a/b² along y, a/c² along z.
  const double R = 0.024;
  const Shape::Nearest s = make("sphere")->nearest(Vec3(0.03, 0.01, -0.02));
  const Mat3 Ps = Mat3::Identity() - s.normal * s.normal.transpose();
  EXPECT_LT((s.curvature - Ps / R).norm(), 1e-12);
  const Shape::Nearest c = make("cylinder")->nearest(Vec3(-0.04, 0, 0.01));
  EXPECT_NEAR(c.curvature(1, 1), 1 / R, 1e-12);
  EXPECT_NEAR(c.curvature(2, 2), 0, 1e-15);
  EXPECT_NEAR(c.distance, 0.016, 1e-15);
  // Lying along y: 0 along y, 1/R around (z); its inertia's axial moment on y.
  const auto lying = make("cylinder", {{"axis", std::string("y")}});
  const Shape::Nearest l = lying->nearest(Vec3(-0.04, 0.01, 0));
  EXPECT_NEAR(l.curvature(1, 1), 0, 1e-15);
  EXPECT_NEAR(l.curvature(2, 2), 1 / R, 1e-12);
  EXPECT_NEAR(l.distance, 0.016, 1e-15);
  EXPECT_EQ(lying->inertia(1.0)(1), make("cylinder")->inertia(1.0)(2));
  // Pointing at the fingers (x): they touch its flat caps.
  const Shape::Nearest f = make("cylinder", {{"axis", std::string("x")}})->nearest(Vec3(-0.04, 0.01, 0));
  EXPECT_EQ(f.normal, Vec3(-1, 0, 0));
  EXPECT_EQ(f.curvature, Mat3::Zero());
  const double a = 0.024, b = 0.018, cc = 0.030;
  const Shape::Nearest e = make("ellipsoid")->nearest(Vec3(0.04, 0, 0));
  EXPECT_NEAR(e.point.x(), a, 1e-15);
  EXPECT_NEAR(e.curvature(1, 1), a / (b * b), 1e-9);
  EXPECT_NEAR(e.curvature(2, 2), a / (cc * cc), 1e-9);
}

TEST(Shapes, TheDefaultBoxIsThePapersCubeBitForBit) {
  // m a²/6 as HandParams wrote it, extent 2W = 0.048 along x.
  const HandParams p;
  const std::shared_ptr<const Shape> box = make("box");
  EXPECT_EQ(box->inertia(p.object_mass), Vec3::Constant(p.object_inertia()));
  EXPECT_EQ(2 * box->support(Vec3::UnitX()), p.object_size);
  EXPECT_TRUE(box->flat_faces());
}

// ---- Rolling on a curved surface against Montana's contact equations.
//
// A fingertip sphere (contact radius h = r − Δr, held fixed) stays put while
// the object turns at a prescribed ω(t) and translates as the engine's rows
// and penetration gradient allow: A_x ẋ = −A_ω ω (rolling without slip, Δr
// constant). The contact point's path over the object (its frame) is then
// compared with Montana's equations for the same relative motion, integrated
// in the surface's own coordinates:
//   ṗ = (K_f + K_o)⁻¹ (Ω × n),  K_f = I/h,  Ω = −Rᵀω
// sphere (latitude θ, longitude φ): K_o = I/R, so ṗ = (1/h + 1/R)⁻¹ Ω × n with
//   R cos θ φ̇ = e_φ·ṗ, R θ̇ = e_θ·ṗ;
// cylinder (angle φ, height z): K_o = diag(1/R, 0) on (e_φ, e_z), so
//   R φ̇ = e_φ·(Ω × n)/(1/h + 1/R), ż = h e_z·(Ω × n).

Vec3 omega_at(double t) { return Vec3(0.6 * std::sin(1.3 * t), 0.9, 0.5 * std::cos(2.1 * t)); }

Mat3 rotate(const Mat3& R, const Vec3& w, double dt) {
  const double a = w.norm() * dt;
  return a > 0 ? Mat3(Eigen::AngleAxisd(a, w.normalized()).toRotationMatrix() * R) : R;
}

/// The object-frame contact point path from the engine's geometry (RK4 on
/// x with the attitude advanced exactly for ω held over each stage).
std::vector<Vec3> engine_path(const Shape& shape, const HandParams& p, const Vec3& tip, double T,
                              int steps) {
  FingerKinematics fk;  // a fixed fingertip: no joint moves it
  fk.tip = tip;
  fk.tip_velocity.setZero();
  fk.omega.setZero();
  fk.J0.setZero();
  fk.Jw.setZero();
  fk.tip_bias.setZero();
  fk.omega_bias.setZero();
  auto xdot = [&](const Mat3& R, const Vec3& x, const Vec3& w) {
    ContactGeometry g;
    contact_geometry_curved(0, p, shape, R, x, Vec3::Zero(), w, fk, g);
    Mat3 Ax;
    Ax.row(0) = g.row_y.segment<3>(6);
    Ax.row(1) = g.row_z.segment<3>(6);
    Ax.row(2) = g.grad_penetration.segment<3>(6);
    const Vec3 rhs(g.row_y.segment<3>(9).dot(w), g.row_z.segment<3>(9).dot(w),
                   g.grad_penetration.segment<3>(9).dot(w));
    return Vec3(Ax.partialPivLu().solve(-rhs));
  };
  Mat3 R = Mat3::Identity();
  Vec3 x = Vec3::Zero();
  const double dt = T / steps;
  std::vector<Vec3> path;
  auto record = [&] {
    ContactGeometry g;
    contact_geometry_curved(0, p, shape, R, x, Vec3::Zero(), Vec3::Zero(), fk, g);
    path.push_back(R.transpose() * (g.point - x));
  };
  record();
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    // RK4 on (x, R) with R advanced along the stage's ω (second order in R
    // per stage, the path's error is O(dt²) there: dt small).
    const Vec3 w1 = omega_at(t), w2 = omega_at(t + dt / 2), w3 = omega_at(t + dt);
    const Vec3 k1 = xdot(R, x, w1);
    const Mat3 Rh = rotate(R, w2, dt / 2);
    const Vec3 k2 = xdot(Rh, x + dt / 2 * k1, w2);
    const Vec3 k3 = xdot(Rh, x + dt / 2 * k2, w2);
    const Mat3 R1 = rotate(rotate(R, w1, dt / 6), w2, 2 * dt / 3);
    const Mat3 Rn = rotate(R1, w3, dt / 6);
    const Vec3 k4 = xdot(Rn, x + dt * k3, w3);
    x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    R = Rn;
    record();
  }
  return path;
}

/// Montana's equations in surface coordinates u = (u0, u1), RK4 with the
/// attitude advanced as in engine_path.
template <class Rate, class Point>
std::vector<Vec3> montana_path(Eigen::Vector2d u, double T, int steps, Rate rate, Point point) {
  Mat3 R = Mat3::Identity();
  const double dt = T / steps;
  std::vector<Vec3> path{point(u)};
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    const Vec3 w1 = omega_at(t), w2 = omega_at(t + dt / 2), w3 = omega_at(t + dt);
    const Mat3 Rh = rotate(R, w2, dt / 2);
    const Mat3 Rn = rotate(rotate(rotate(R, w1, dt / 6), w2, 2 * dt / 3), w3, dt / 6);
    const Eigen::Vector2d k1 = rate(u, Vec3(-R.transpose() * w1));
    const Eigen::Vector2d k2 = rate(u + dt / 2 * k1, Vec3(-Rh.transpose() * w2));
    const Eigen::Vector2d k3 = rate(u + dt / 2 * k2, Vec3(-Rh.transpose() * w2));
    const Eigen::Vector2d k4 = rate(u + dt * k3, Vec3(-Rn.transpose() * w3));
    u += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    R = Rn;
    path.push_back(point(u));
  }
  return path;
}

double max_gap(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}

double path_length(const std::vector<Vec3>& a) {
  double s = 0;
  for (std::size_t i = 1; i < a.size(); ++i) s += (a[i] - a[i - 1]).norm();
  return s;
}

TEST(RollingOnACurvedSurface, TheContactPathOnASphereIsMontanas) {
  const HandParams p;  // r = 15 mm
  const double R = 0.024, dr = 0.0015, h = p.tip_radius - dr, T = 2;
  const int steps = 4000;
  const std::vector<Vec3> engine =
      engine_path(*make("sphere", {{"radius", R}}), p, Vec3(-(R + h), 0, 0), T, steps);
  // u = (θ, φ), starting at (0, π): the point (−R, 0, 0).
  auto point = [&](const Eigen::Vector2d& u) {
    return Vec3(R * std::cos(u(0)) * std::cos(u(1)), R * std::cos(u(0)) * std::sin(u(1)),
                R * std::sin(u(0)));
  };
  auto rate = [&](const Eigen::Vector2d& u, const Vec3& Omega) {
    const double th = u(0), ph = u(1);
    const Vec3 n(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th));
    const Vec3 e_ph(-std::sin(ph), std::cos(ph), 0);
    const Vec3 e_th(-std::sin(th) * std::cos(ph), -std::sin(th) * std::sin(ph), std::cos(th));
    const Vec3 pdot = Omega.cross(n) / (1 / h + 1 / R);
    return Eigen::Vector2d(e_th.dot(pdot) / R, e_ph.dot(pdot) / (R * std::cos(th)));
  };
  const std::vector<Vec3> montana = montana_path(Eigen::Vector2d(0, M_PI), T, steps, rate, point);
  EXPECT_GT(path_length(engine), 0.01);  // the contact travels over 1 cm of the ball
  EXPECT_LT(max_gap(engine, montana), 1e-9) << "path length " << path_length(engine);
  // A flat-fingertip or flat-object law would not: K_o left out moves it 1/(1 + h/R) too far.
  auto flat = [&](const Eigen::Vector2d& u, const Vec3& Omega) {
    return Eigen::Vector2d(rate(u, Omega) * (1 + h / R));
  };
  EXPECT_GT(max_gap(engine, montana_path(Eigen::Vector2d(0, M_PI), T, steps, flat, point)), 1e-3);
}

TEST(RollingOnACurvedSurface, TheContactPathOnACylinderIsMontanas) {
  const HandParams p;
  const double R = 0.024, H = 0.2, dr = 0.0015, h = p.tip_radius - dr, T = 2;
  const int steps = 4000;
  const std::vector<Vec3> engine = engine_path(
      *make("cylinder", {{"radius", R}, {"height", H}}), p, Vec3(-(R + h), 0, 0), T, steps);
  // u = (φ, z), starting at (π, 0).
  auto point = [&](const Eigen::Vector2d& u) {
    return Vec3(R * std::cos(u(0)), R * std::sin(u(0)), u(1));
  };
  auto rate = [&](const Eigen::Vector2d& u, const Vec3& Omega) {
    const Vec3 n(std::cos(u(0)), std::sin(u(0)), 0), e_ph(-std::sin(u(0)), std::cos(u(0)), 0);
    const Vec3 w = Omega.cross(n);
    return Eigen::Vector2d(e_ph.dot(w) / (1 / h + 1 / R) / R, h * w.z());
  };
  const std::vector<Vec3> montana = montana_path(Eigen::Vector2d(M_PI, 0), T, steps, rate, point);
  EXPECT_GT(path_length(engine), 0.01);
  EXPECT_LT(max_gap(engine, montana), 1e-9) << "path length " << path_length(engine);
}

// ---- The paper scenario on every shape.

struct ShapeRun {
  const char* config;
  const char* shape;  ///< an object.shape override, or ""
  const char* name;   ///< the test's name for an override
};

void PrintTo(const ShapeRun& r, std::ostream* o) { *o << r.config << " " << r.shape; }
std::string run_name(const ShapeRun& r) {
  const std::string c = *r.shape ? r.name : std::strchr(r.config, '-') + 1;
  return c.substr(0, c.find('.'));
}

class PaperOnShape : public ::testing::TestWithParam<ShapeRun> {};

TEST_P(PaperOnShape, RollsWithoutSlipAndClosesTheEnergyAudit) {
  // paper-consistent (the strain's gradient on both sides, dopri5 at rtol
  // 1e-8): the audit closes to 1e-10 of E0, and ‖A v‖ stays at the
  // integrator's level as on the cube (PaperScenario.RollingConstraintHoldsAlongTheRun).
  std::vector<std::string> set{"contact.torsion.plugin=paper-consistent",
                               "integrator={plugin: dopri5, params: {rtol: 1.0e-8, atol: 1.0e-10}}"};
  if (*GetParam().shape) set.push_back(std::string("object.shape=") + GetParam().shape);
  Simulation sim = test::simulation(GetParam().config, set);
  const RunResult r = run_simulation(sim);
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  EXPECT_LT(r.max_constraint_residual, 1e-9);
  const double E0 = r.samples.front().energy;
  EXPECT_LT(r.max_audit_residual, 1e-10 * E0) << "E0 = " << E0;
}

INSTANTIATE_TEST_SUITE_P(
    EveryShape, PaperOnShape,
    ::testing::Values(ShapeRun{"configs/paper-reference.yaml", "", ""},
                      ShapeRun{"configs/paper-box.yaml", "", ""},
                      ShapeRun{"configs/paper-sphere.yaml", "", ""},
                      ShapeRun{"configs/paper-cylinder.yaml", "", ""},
                      ShapeRun{"configs/paper-cylinder.yaml",
                               "{plugin: cylinder, params: {radius: 0.024, height: 0.06, axis: y}}",
                               "cylinder_lying"},
                      ShapeRun{"configs/paper-cylinder.yaml",
                               "{plugin: cylinder, params: {radius: 0.03, height: 0.048, axis: x}}",
                               "cylinder_on_its_caps"},
                      ShapeRun{"configs/paper-reference.yaml", "{plugin: ellipsoid}", "ellipsoid"}),
    [](const ::testing::TestParamInfo<ShapeRun>& i) { return run_name(i.param); });

class SlippingOnShape : public ::testing::TestWithParam<const char*> {};

TEST_P(SlippingOnShape, StaysOnItsLimitSurfacesAndClosesTheEnergyAudit) {
  // The bounded slipping patch (elasto-plastic, μ = 1) on the ramps, the
  // contact frame the curved surface's: s ≤ 1 + 1e-6 and |M_t| ≤ f a (1 + 1e-6)
  // at every sample, and the audit closed with the consistent strain.
  std::vector<std::string> set{"contact.torsion.plugin=paper-consistent",
                               "contact.tangential.plugin=elasto-plastic",
                               "contact.friction.mu=1",
                               "integrator={plugin: dopri5, params: {rtol: 1.0e-8, atol: 1.0e-10}}",
                               std::string("object.shape=") + GetParam()};
  Simulation sim = test::simulation("configs/paper-ramps.yaml", set);
  const RunResult r = run_simulation(sim);
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  double s_max = 0, rolling_max = 0, sliding = 0;
  for (const Sample& x : r.samples)
    for (int i = 0; i < 2; ++i) {
      const FrictionDemand d = friction_demand(x, i, sim.config.hand);
      s_max = std::max(s_max, d.utilization);
      rolling_max = std::max(rolling_max, d.rolling_ratio);
      sliding += x.patch[static_cast<std::size_t>(i)].sliding;
    }
  EXPECT_LE(s_max, 1 + 1e-6);
  EXPECT_LE(rolling_max, 1 + 1e-6);
  EXPECT_GT(sliding, 10) << "the patch should slide on some samples";
  EXPECT_LT(r.max_audit_residual, 1e-10 * r.samples.front().energy);
}

INSTANTIATE_TEST_SUITE_P(CurvedShapes, SlippingOnShape,
                         ::testing::Values("{plugin: sphere}", "{plugin: cylinder}",
                                           "{plugin: ellipsoid}"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           const std::string p = i.param;
                           const auto a = p.find(": ") + 2;
                           return p.substr(a, p.find('}') - a);
                         });

// Every normal and torsion model, and the controllers, on the ball and the
// cylinder (model_library_test's PaperScenarioWith, on curved surfaces):
// the run ends ok with the virtual position at its setpoint, ‖A v‖ at the
// integrator's level and, for the conservative ones, the audit closed. (Not
// f_i = f_d as on the cube: on a ball the controller's grasp term, along the
// line between the tip centres, is no longer along both contact normals once
// the contacts have rolled, and the rolling forces carry part of it: 0.498
// and 0.554 N at 10 s with paper-consistent, with 0.25 N of rolling force.)
struct ModelOnShape {
  const char *shape, *config, *section, *plugin;
  bool conservative;
};
void PrintTo(const ModelOnShape& m, std::ostream* o) { *o << m.plugin << " on " << m.shape; }

class EveryModelOnAShape : public ::testing::TestWithParam<ModelOnShape> {};

TEST_P(EveryModelOnAShape, RunsToTheEndAndClosesTheEnergyAuditWhereConservative) {
  const ModelOnShape& m = GetParam();
  std::vector<std::string> o = {std::string(m.section) + "={plugin: " + m.plugin + "}",
                                std::string("object.shape={plugin: ") + m.shape + "}",
                                test::kReferenceIntegrator};
  if (std::string(m.section) != "contact.torsion")
    o.push_back("contact.torsion.plugin=paper-consistent");
  Simulation sim = test::simulation(m.config, o);
  const RunResult r = run_simulation(sim);
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  const Sample& s = r.samples.back();
  if (std::string(m.plugin) != "oracle") {  // the oracle is another law (model_library_test)
    EXPECT_LT((s.virtual_position - s.setpoint.position).norm(), 1e-3);
  }
  for (int i = 0; i < 2; ++i) EXPECT_GT(s.normal_force[i], 0);
  EXPECT_LT(r.max_constraint_residual, 1e-9);
  if (m.conservative) {
    EXPECT_LT(r.max_audit_residual, 1e-6 * r.initial_energy);
  }
}

std::vector<ModelOnShape> models_on_shapes() {
  std::vector<ModelOnShape> v;
  for (const char* shape : {"sphere", "cylinder"}) {
    const char *steps = "configs/paper-reference.yaml", *ramps = "configs/paper-ramps.yaml";
    for (const ModelOnShape& m : std::initializer_list<ModelOnShape>{
             {shape, steps, "contact.torsion", "paper-consistent", true},
             {shape, ramps, "contact.torsion", "spin-only", true},
             {shape, ramps, "contact.torsion", "viscous", true},
             {shape, ramps, "contact.torsion", "coulomb-patch", true},
             {shape, ramps, "contact.torsion", "lugre-spin", true},
             {shape, ramps, "contact.torsion", "none", true},
             {shape, steps, "contact.normal", "hertz", true},
             {shape, steps, "contact.normal", "hunt-crossley", true},
             {shape, steps, "contact.normal", "kelvin-voigt", true},
             {shape, steps, "controller", "paper-no-torsion", true},
             {shape, ramps, "controller", "oracle", false}})
      v.push_back(m);
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(CurvedShapes, EveryModelOnAShape, ::testing::ValuesIn(models_on_shapes()),
                         [](const ::testing::TestParamInfo<ModelOnShape>& i) {
                           std::string n = std::string(i.param.plugin) + "_on_" + i.param.shape;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(PaperOnShape, AContactThatReachesAnEdgeStopsTheRunNamingTheShape) {
  // A 4 mm tall cylinder: the fingertips, which rise and fall by more during
  // the run, reach its rims, where the curvature is not defined.
  Simulation sim = test::simulation("configs/paper-cylinder.yaml",
                                    {"object.shape={plugin: cylinder, params: {height: 0.004}}"});
  const RunResult r = run_simulation(sim);
  EXPECT_NE(r.status, RunStatus::Ok);
  test::expect_contains(r.status_message, "shape plugin 'cylinder'");
  test::expect_contains(r.status_message, "curvature");
}

TEST(PaperOnShape, AContactThatWalksOffABoxFaceStopsTheRunAtTheEdge) {
  // The paper scenario on a box only 10 mm wide in y: finger 2's contact
  // walks ~5 mm in y before 3.1 s (on the 48 mm cube it stays on the face).
  const double half_y = 0.005;
  Simulation sim = test::simulation(
      "configs/paper.yaml", {"object.shape={plugin: box, params: {x: 0.048, y: 0.010, z: 0.048}}"});
  const RunResult r = run_simulation(sim);
  ASSERT_EQ(r.status, RunStatus::ContactLost) << r.status_message;
  test::expect_contains(r.status_message, "finger 2's contact left the object's +x face");
  test::expect_contains(r.status_message, "shape plugin 'box'");
  ASSERT_GE(r.samples.size(), 2u);
  // While the run ran, both contacts were on their faces ...
  double max_y = 0;
  for (const Sample& s : r.samples)
    for (int i = 0; i < 2; ++i) max_y = std::max(max_y, std::abs(s.locus[i](0)));
  EXPECT_LE(max_y, half_y);
  // ... and it stopped at the step that crossed the edge, not before: the gap
  // left at the last sample is what the contact covers, at its speed there,
  // until the stop.
  const std::size_t n = r.samples.size();
  const Sample &a = r.samples[n - 2], &b = r.samples[n - 1];
  const double t_b = r.time[n - 1], speed = std::abs(b.locus[1](0) - a.locus[1](0)) / (t_b - r.time[n - 2]);
  const double gap = half_y - std::abs(b.locus[1](0));
  EXPECT_GT(speed, 0);
  EXPECT_LE(gap, 1.5 * speed * (r.status_time - t_b) + 1e-12)
      << "gap " << gap << " m, speed " << speed << " m/s, stop " << r.status_time << " s";
}

}  // namespace
}  // namespace torsim
