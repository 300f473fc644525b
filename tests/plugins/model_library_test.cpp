// The model library (issue 4): every plugin through the test kit, the
// properties that set each model apart, and the paper scenario with each.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/support.hpp"
#include "torsim/testing/model_checks.hpp"

namespace torsim {
namespace {

template <class T>
std::shared_ptr<T> make(PluginKind kind, const std::string& name,
                        const std::map<std::string, ParamValue>& set = {}) {
  ParamSet p = default_params(test::registry().find(kind, name).params);
  for (const auto& [k, v] : set) p.set(k, v);
  return test::registry().create_as<T>(kind, name, p);
}

class NormalLaw : public ::testing::TestWithParam<std::string> {};
class TorsionLaw : public ::testing::TestWithParam<std::string> {};

TEST_P(NormalLaw, PassesThePluginTestKit) {
  EXPECT_TRUE(testing::check_normal_model(*make<NormalModel>(PluginKind::Normal, GetParam())));
}

TEST_P(NormalLaw, MatchedDefaultsGiveThePapersEquilibriumPenetration) {
  // Each law's defaults are matched to the paper at f_d: same Δr_0 = √(f_d/k_f).
  const Simulation sim =
      test::simulation("configs/paper-reference.yaml", {"contact.normal={plugin: " + GetParam() + "}"});
  std::array<ContactGeometry, 2> g;
  sim.hand->contacts(sim.y0, g);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(g[i].penetration, std::sqrt(0.5 / 2.0e5), 1e-9);
}

class ClampedNormalLaw : public ::testing::TestWithParam<std::string> {};

TEST_P(ClampedNormalLaw, NeverPulls) {
  const auto m = make<NormalModel>(PluginKind::Normal, GetParam());
  for (double dr : {1e-5, 1e-3, 4e-3})
    for (double rate : {-10.0, -1.0, -0.1, 0.0, 0.1}) {
      ContactState c;
      c.radius = 0.015;
      c.penetration = dr;
      c.penetration_rate = rate;
      const auto r = m->evaluate(c, {}, {});
      EXPECT_GE(r.force, 0.0) << dr << " " << rate;
      EXPECT_GE(r.dissipation, 0.0) << dr << " " << rate;
    }
}

INSTANTIATE_TEST_SUITE_P(Library, NormalLaw,
                         ::testing::Values("lumped-quadratic", "hertz", "hunt-crossley",
                                           "kelvin-voigt"));
INSTANTIATE_TEST_SUITE_P(Library, ClampedNormalLaw,
                         ::testing::Values("hertz", "hunt-crossley", "kelvin-voigt"));

TEST(LumpedQuadratic, PullsWhenSeparatingFastAsEquationEightIsPrinted) {
  // f = k_f Δr² + b_f Δṙ is not clamped in the paper: the damping term wins
  // over the spring when Δṙ < −k_f Δr² / b_f, which the clamped laws prevent.
  const auto m = make<NormalModel>(PluginKind::Normal, "lumped-quadratic");
  ContactState c;
  c.radius = 0.015;
  c.penetration = c.penetration0 = 1e-3;
  c.penetration_rate = -10.0;
  EXPECT_LT(m->evaluate(c, {}, {}).force, 0.0);
  c.penetration_rate = 0.0;
  EXPECT_GT(m->evaluate(c, {}, {}).force, 0.0);
}

TEST_P(TorsionLaw, PassesThePluginTestKit) {
  EXPECT_TRUE(testing::check_torsion_model(*make<TorsionModel>(PluginKind::Torsion, GetParam())));
}

INSTANTIATE_TEST_SUITE_P(Library, TorsionLaw,
                         ::testing::Values("paper-consistent", "spin-only", "viscous",
                                           "coulomb-patch", "lugre-spin", "none"));

ContactState rolling_contact(const Vec3& relative) {
  ContactState c;
  c.radius = 0.015;
  c.penetration = c.penetration0 = 1.58e-3;
  c.normal_force = 0.5;
  c.J_omega = c.J_omega0 = omega_jacobian(Vec3(2.1, -1.6, 0));
  c.omega_tip = Vec3(0.3, -0.2, 0.1);
  c.omega_object = c.omega_tip + relative;
  return c;
}

TEST(SpinOnly, NoTorqueUnderPureRollingWhereThePapersModelResists) {
  // Relative rotation about r_Y (rolling on the face), no spin about r_X, no strain yet.
  const ContactState c = rolling_contact(Vec3(0, 0.5, 0));
  double z3[3] = {0, 0, 0}, zd3[3], z1[1] = {0}, zd1[1];
  const auto spin = make<TorsionModel>(PluginKind::Torsion, "spin-only")->evaluate(c, z1, zd1);
  const auto paper = make<TorsionModel>(PluginKind::Torsion, "paper")->evaluate(c, z3, zd3);
  EXPECT_LT(spin.object_torque.norm(), 1e-18);
  EXPECT_EQ(zd1[0], 0.0);
  EXPECT_GT(paper.object_torque.norm(), 1e-5);
  // Spin about r_X is resisted by both.
  EXPECT_GT(make<TorsionModel>(PluginKind::Torsion, "spin-only")
                ->evaluate(rolling_contact(Vec3(0.5, 0, 0)), z1, zd1)
                .object_torque.norm(),
            1e-5);
}

TEST(Viscous, StoresNothing) {
  const auto m = make<TorsionModel>(PluginKind::Torsion, "viscous");
  EXPECT_EQ(m->state_size(), 0);
  std::mt19937 g(3);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int k = 0; k < 50; ++k) {
    const auto r = m->evaluate(rolling_contact(Vec3(u(g), u(g), u(g))), {}, {});
    EXPECT_EQ(r.energy, 0.0);
    EXPECT_GE(r.dissipation, 0.0);
  }
}

TEST(CoulombPatch, NeverExceedsThePatchLimit) {
  for (const char* pressure : {"hertz", "uniform"}) {
    const auto m = make<TorsionModel>(PluginKind::Torsion, "coulomb-patch",
                                      {{"pressure", std::string(pressure)}, {"mu", 0.8}});
    const double c_p = std::string(pressure) == "hertz" ? 3 * M_PI / 16 : 2.0 / 3.0;
    std::mt19937 g(4);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < 200; ++k) {
      ContactState c = rolling_contact(Vec3(u(g), u(g), u(g)) * std::pow(10.0, 3 * u(g)));
      c.penetration = 2e-3 * (1 + u(g));
      c.normal_force = 1 + u(g);
      const double a = std::sqrt(2 * c.radius * c.penetration - c.penetration * c.penetration);
      const double M = c.normal.dot(-m->evaluate(c, {}, {}).object_torque);
      EXPECT_LE(std::abs(M), c_p * 0.8 * a * c.normal_force * (1 + 1e-12));
    }
  }
}

TEST(LugreSpin, ReducesToSpinOnlyWhenItsLimitsAreLarge) {
  const auto lugre =
      make<TorsionModel>(PluginKind::Torsion, "lugre-spin", {{"mu", 1e11}, {"mu_s", 1e11}});
  const auto spin = make<TorsionModel>(PluginKind::Torsion, "spin-only");
  std::mt19937 g(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 50; ++k) {
    const ContactState c = rolling_contact(Vec3(u(g), u(g), u(g)));
    const double z[1] = {0.2 * u(g)};
    double za[1], zb[1];
    const auto a = lugre->evaluate(c, z, za), b = spin->evaluate(c, z, zb);
    EXPECT_NEAR(za[0], zb[0], 1e-9 * std::abs(zb[0]) + 1e-15);
    EXPECT_LT((a.object_torque - b.object_torque).norm(), 1e-9 * b.object_torque.norm() + 1e-18);
    EXPECT_LT((a.finger_torque - b.finger_torque).norm(), 1e-9 * b.finger_torque.norm() + 1e-18);
    EXPECT_NEAR(a.energy, b.energy, 1e-12 * b.energy + 1e-20);
  }
}

/// Unequal approach angles (the object shifted 2 mm towards finger 2) and
/// both torsional joints turning the same way, one revolution over 8 s.
RunResult drift_run(const std::string& torsion, double t_end) {
  Simulation sim = test::simulation(
      "configs/paper-ramps.yaml",
      {"contact.torsion={plugin: " + torsion + "}", "scenario.object_position=[0.052, 0.085, 0]",
       "task.schedule=[{t: 1.0, torsion: [6.283, 6.283], ramp: 8.0}]",
       "t_end=" + std::to_string(t_end)});
  return run_simulation(sim);
}

double strain_at(const RunResult& r, double t) {
  const auto it = std::lower_bound(r.time.begin(), r.time.end(), t - 1e-9);
  const Sample& s = r.samples[static_cast<std::size_t>(it - r.time.begin())];
  return s.strain_energy[0] + s.strain_energy[1];
}

TEST(LugreSpin, StrainStaysBoundedUnderOneWayRotationWhereThePapersGrows) {
  const RunResult paper = drift_run("paper", 4.0);
  ASSERT_GE(paper.time.back(), 4.0 - 1e-9) << paper.status_message;
  EXPECT_GT(strain_at(paper, 4.0), 2 * strain_at(paper, 2.5)) << "the paper's strain grows";
  // Up to 4.3 s: the joints have turned 0.41 revolution, and the contacts
  // have walked ~24 mm over the faces (finger 2's leaves its face over the
  // edge at 4.45 s, where the run stops: the faces are bounded).
  const RunResult lugre = drift_run("lugre-spin", 4.3);
  ASSERT_EQ(lugre.status, RunStatus::Ok) << lugre.status_message;
  // Bounded by the static limit M_s²/(2σ0) per contact (M_s = c_p μ_s a f at
  // the largest patch limit the run reached), and not growing with the turns.
  double peak = 0, Ms = 0;
  for (const Sample& s : lugre.samples) {
    peak = std::max(peak, s.strain_energy[0] + s.strain_energy[1]);
    for (int i = 0; i < 2; ++i) {
      const double a = std::sqrt(ContactState::area(0.015, s.penetration[i]) / M_PI);
      Ms = std::max(Ms, 3 * M_PI / 16 * 1.2 * a * s.normal_force[i]);
    }
  }
  const double sigma0 = 100 * ContactState::area(0.015, std::sqrt(0.5 / 2e5));
  EXPECT_LT(peak, 2 * Ms * Ms / (2 * sigma0));
  EXPECT_LT(strain_at(lugre, 4.0), strain_at(lugre, 2.5));
  EXPECT_LT(strain_at(lugre, 4.0), 0.01 * strain_at(paper, 4.0));
}

/// The paper scenario with each model: steps where the model holds the
/// cube through them, the 0.1 s ramps where it lets the cube roll freely.
struct Combination {
  std::string config, section, plugin;
  bool conservative;
};

class PaperScenarioWith : public ::testing::TestWithParam<Combination> {};

TEST_P(PaperScenarioWith, RunsToTheEndAndClosesTheEnergyAuditWhereConservative) {
  const Combination& c = GetParam();
  std::vector<std::string> o = {c.section + "={plugin: " + c.plugin + "}", test::kReferenceIntegrator};
  if (c.section != "contact.torsion") o.push_back("contact.torsion.plugin=paper-consistent");
  Simulation sim = test::simulation(c.config, o);
  const RunResult r = run_simulation(sim);
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  const Sample& s = r.samples.back();
  // The paper's controller (and its variants on its virtual frame) reach x_d;
  // the oracle is a different law whose accuracy is a study's question.
  if (c.plugin != "oracle") {
    EXPECT_LT((s.virtual_position - s.setpoint.position).norm(), 1e-3);
  }
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(s.normal_force[i], 0.5, 0.05);
  EXPECT_LT(r.max_constraint_residual, 1e-9);
  if (c.conservative) {
    EXPECT_LT(r.max_audit_residual, 1e-6 * r.initial_energy);
  }
}

void PrintTo(const Combination& c, std::ostream* os) {
  *os << c.plugin << " on " << c.config;
}

std::string name_of(const ::testing::TestParamInfo<Combination>& i) {
  std::string n = i.param.plugin + (i.param.config == "configs/paper-reference.yaml" ? "_steps" : "_ramps");
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(
    EveryModel, PaperScenarioWith,
    ::testing::Values(
        Combination{"configs/paper-reference.yaml", "contact.torsion", "paper-consistent", true},
        Combination{"configs/paper-ramps.yaml", "contact.torsion", "spin-only", true},
        Combination{"configs/paper-ramps.yaml", "contact.torsion", "viscous", true},
        Combination{"configs/paper-ramps.yaml", "contact.torsion", "coulomb-patch", true},
        Combination{"configs/paper-ramps.yaml", "contact.torsion", "lugre-spin", true},
        Combination{"configs/paper-ramps.yaml", "contact.torsion", "none", true},
        Combination{"configs/paper-reference.yaml", "contact.normal", "hertz", true},
        Combination{"configs/paper-reference.yaml", "contact.normal", "hunt-crossley", true},
        Combination{"configs/paper-reference.yaml", "contact.normal", "kelvin-voigt", true},
        Combination{"configs/paper-reference.yaml", "controller", "paper-no-torsion", true},
        Combination{"configs/paper-ramps.yaml", "controller", "oracle", false}),
    name_of);

TEST(FreeRollingModels, LoseTheCubeOnTheAttitudeStepAndKeepItWithRamps) {
  // The MuJoCo observation of the issue, on this model: with no resistance to
  // rolling, the 0.1 rad step of θ_d throws the cube out shortly after 3 s.
  for (const char* m : {"spin-only", "none"}) {
    Simulation sim = test::simulation("configs/paper-reference.yaml",
                                      {std::string("contact.torsion={plugin: ") + m + "}"});
    const RunResult r = run_simulation(sim);
    EXPECT_EQ(r.status, RunStatus::ContactLost) << m;
    EXPECT_GT(r.status_time, 3.0);
    EXPECT_LT(r.status_time, 3.2);
  }
}

TEST(Controllers, PaperNoTorsionAndOraclePassTheKit) {
  Setpoint sp;
  sp.position = Vec3(0.055, 0.095, 0);
  sp.attitude = 0.1;
  sp.torsion = {0.5, -0.5};
  sp.grasp_force = 0.5;
  EXPECT_TRUE(testing::check_controller(
      *make<Controller>(PluginKind::Controller, "paper-no-torsion"), HandParams{}, sp));
  const auto oracle = make<Controller>(PluginKind::Controller, "oracle");
  // Not a potential law on q (it claims so): the kit's finite/dissipation checks only.
  EXPECT_FALSE(oracle->claims().conservative);
  EXPECT_TRUE(testing::check_controller(*oracle, HandParams{}, sp));
  EXPECT_TRUE(oracle->uses_object_sensing());
  EXPECT_FALSE(make<Controller>(PluginKind::Controller, "paper")->uses_object_sensing());
}

TEST(StiffIntegrator, RodasAgreesWithDopri5AndTakesFarFewerStepsOnStiffFriction) {
  // Regularized Coulomb spin friction with ε = 0.01 rad/s: a stiff mode.
  const std::vector<std::string> base = {
      "contact.torsion={plugin: coulomb-patch, params: {epsilon: 0.01}}", "t_end=1.5"};
  auto with = [&](const std::string& integ) {
    auto o = base;
    o.push_back("integrator=" + integ);
    Simulation sim = test::simulation("configs/paper-ramps.yaml", o);
    return run_simulation(sim);
  };
  const RunResult ref = with("{plugin: dopri5, params: {rtol: 1e-10, atol: 1e-12}}");
  const RunResult explicit_ = with("{plugin: dopri5, params: {rtol: 1e-6, atol: 1e-9}}");
  const RunResult stiff = with("{plugin: rodas, params: {rtol: 1e-6, atol: 1e-9}}");
  ASSERT_EQ(stiff.status, RunStatus::Ok) << stiff.status_message;
  const Eigen::VectorXd d = (stiff.final_state - ref.final_state).head<StateLayout::base>();
  EXPECT_LT(d.lpNorm<Eigen::Infinity>() /
                ref.final_state.head<StateLayout::base>().lpNorm<Eigen::Infinity>(),
            1e-5);
  EXPECT_LT(stiff.stats.steps * 10, explicit_.stats.steps)
      << stiff.stats.steps << " vs " << explicit_.stats.steps;
}

}  // namespace
}  // namespace torsim
