// The test kit itself (core/sdk/include/torsim/testing): it rejects a model that
// creates energy in every run, not by seed luck; each invariant is a named
// check that runs alone and reports the output, expected, actual and
// tolerance; a model's claims decide which checks apply.
#include <gtest/gtest.h>

#include <cstdlib>

#include "support/support.hpp"
#include "torsim/testing/integrator_checks.hpp"
#include "torsim/testing/model_checks.hpp"

namespace torsim {
namespace {

/// Dahl spin friction about the contact normal, as in the textbooks (with the
/// LuGre bristle damping σ1 ż):
///   ż = s − σ0 |s| z / M_c,  M = σ0 z + σ1 ż + σ2 s,  E = σ0 z²/2,
///   M_c = (3π/16) μ a f.
/// `honest`: D = M s − σ0 z ż (the power balance, negative past the edge
/// |z| = M_c/σ0 at a fast spin); otherwise D = σ0²|s| z²/M_c + σ1 ż² + σ2 s²,
/// the "obvious" non-negative terms, which do not balance the power.
class TextbookDahl final : public TorsionModel {
 public:
  TextbookDahl(double sigma1, bool honest, bool declares_edge, ModelClaims claims = {})
      : sigma1_(sigma1), honest_(honest), edge_(declares_edge), claims_(claims) {}

 private:
  ModelClaims do_claims() const override { return claims_; }
  static constexpr double kSigma0 = 0.0141, kSigma2 = 0.0, kMu = 1.0;
  static double limit(const ContactState& c) {
    return std::max(3 * M_PI / 16 * kMu * ContactState::contact_radius(c.radius, c.penetration) *
                        c.normal_force,
                    1e-12);
  }
  int do_state_size() const override { return 1; }
  void do_initial_state(const ContactState&, StateOut z) const override { z[0] = 0; }
  void do_state_edges(const ContactState& c, StateOut e) const override {
    e[0] = edge_ ? limit(c) / kSigma0 : std::numeric_limits<double>::quiet_NaN();
  }
  Result do_evaluate(const ContactState& c, StateIn z, StateOut zd) const override {
    const double s = c.normal.dot(c.omega_object - c.omega_tip);
    const double Mc = limit(c);
    zd[0] = s - kSigma0 * std::abs(s) * z[0] / Mc;
    const double M = kSigma0 * z[0] + sigma1_ * zd[0] + kSigma2 * s;
    Result r = Result::spin(c, M);
    r.energy = 0.5 * kSigma0 * z[0] * z[0];
    r.dissipation = honest_ ? M * s - kSigma0 * z[0] * zd[0]
                            : kSigma0 * kSigma0 * std::abs(s) * z[0] * z[0] / Mc +
                                  sigma1_ * zd[0] * zd[0] + kSigma2 * s * s;
    return r;
  }
  double sigma1_;
  bool honest_, edge_;
  ModelClaims claims_;
};

/// σ1 = the paper's b_ω at its contact area, 30 π (2 r Δr − Δr²).
const double kSigma1 = 30 * ContactState::area(0.015, 1.58e-3);

std::string message(const ::testing::AssertionResult& r) { return r.message(); }

TEST(TorsionKit, RejectsTheTextbookDahlLawAtEverySeedAndNamesPassivity) {
  for (bool edge : {true, false}) {
    const TextbookDahl dahl(kSigma1, /*honest=*/true, edge);
    for (unsigned seed = 1; seed <= 20; ++seed) {
      testing::KitOptions o;
      o.seed = seed;
      o.random_states = 0;  // not by luck: the trajectory and the edges alone find it
      const ::testing::AssertionResult r = testing::check_torsion_model(dahl, o);
      ASSERT_FALSE(r) << "seed " << seed;
      const std::string m = message(r);
      EXPECT_NE(m.find("passivity: "), std::string::npos) << m;
      EXPECT_NE(m.find("dissipation = -"), std::string::npos) << m;
      EXPECT_NE(m.find("expected >= 0"), std::string::npos) << m;
      EXPECT_NE(m.find("seed " + std::to_string(seed)), std::string::npos) << m;
      // The honest booking balances the power: that check passes, alone.
      o.only = {"energy_balance"};
      EXPECT_TRUE(testing::check_torsion_model(dahl, o)) << "seed " << seed;
    }
    // With the default options (random states too) as well.
    EXPECT_FALSE(testing::check_torsion_model(dahl));
  }
}

// A model that claims less than it must (not passive; a false D and not
// conservative) skips the checks that would reject it, and passes; with the
// checks required (KitOptions::require) it fails, naming them (issue 36).
TEST(TorsionKit, AnUnderClaimingDahlLawFailsTheChecksItIsRequiredToPass) {
  const TextbookDahl not_passive(kSigma1, /*honest=*/true, true, ModelClaims{false, true});
  const TextbookDahl false_d(kSigma1, /*honest=*/false, true, ModelClaims{true, false});
  testing::KitOptions lax;
  lax.print = false;
  const ::testing::AssertionResult a = testing::check_torsion_model(not_passive, lax);
  ASSERT_TRUE(a) << "claiming less, it skips passivity";
  EXPECT_NE(message(a).find("skipped: passivity (not claimed)"), std::string::npos) << a.message();
  EXPECT_TRUE(testing::check_torsion_model(false_d, lax));
  testing::KitOptions strict;
  strict.require = {"passivity", "energy_balance"};
  const ::testing::AssertionResult b = testing::check_torsion_model(not_passive, strict);
  ASSERT_FALSE(b);
  EXPECT_NE(message(b).find("passivity: "), std::string::npos) << b.message();
  EXPECT_NE(message(b).find("dissipation = -"), std::string::npos) << b.message();
  EXPECT_NE(message(b).find("required though not claimed (KitOptions::require): passivity"),
            std::string::npos)
      << b.message();
  const ::testing::AssertionResult c = testing::check_torsion_model(false_d, strict);
  ASSERT_FALSE(c);
  EXPECT_NE(message(c).find("energy_balance: "), std::string::npos) << c.message();
  // A model that claims what it does passes the required checks, and says so.
  const TextbookDahl honest(0.0, true, true);
  ::testing::internal::CaptureStdout();
  const ::testing::AssertionResult d = testing::check_torsion_model(honest, strict);
  const std::string printed = ::testing::internal::GetCapturedStdout();
  EXPECT_TRUE(d) << d.message();
  EXPECT_NE(printed.find("[ kit      ] torsion model: passed; checks run: "), std::string::npos)
      << printed;
  EXPECT_NE(printed.find("passivity ("), std::string::npos) << printed;
  EXPECT_NE(printed.find("energy_balance ("), std::string::npos) << printed;
}

TEST(TorsionKit, RejectsTheTextbookDahlLawThatBooksOnlyTheObviousDissipation) {
  const TextbookDahl dahl(kSigma1, /*honest=*/false, true);
  const ::testing::AssertionResult r = testing::check_torsion_model(dahl);
  ASSERT_FALSE(r);
  const std::string m = message(r);
  EXPECT_NE(m.find("energy_balance: "), std::string::npos) << m;
  EXPECT_NE(m.find("dE/dt = "), std::string::npos) << m;
  EXPECT_NE(m.find("(tolerance "), std::string::npos) << m;
}

TEST(TorsionKit, AcceptsTheDahlLawWithoutBristleDampingAtEverySeed) {
  // σ1 = 0: D = σ0²|s| z²/M_c ≥ 0 at every state, the law is passive.
  const TextbookDahl dahl(0.0, true, true);
  for (unsigned seed = 1; seed <= 5; ++seed) {
    testing::KitOptions o;
    o.seed = seed;
    EXPECT_TRUE(testing::check_torsion_model(dahl, o)) << "seed " << seed;
  }
}

/// Returns a NaN finger torque about joint 2 once the spin exceeds 10 rad/s.
class NanAtFastSpin final : public TorsionModel {
  Result do_evaluate(const ContactState& c, StateIn, StateOut) const override {
    const double s = c.normal.dot(c.omega_object - c.omega_tip);
    Result r = Result::spin(c, 1e-3 * s);
    if (std::abs(s) > 10) r.finger_torque[1] = std::numeric_limits<double>::quiet_NaN();
    r.dissipation = 1e-3 * s * s;
    return r;
  }
};

TEST(TorsionKit, NamesTheNonFiniteOutput) {
  const ::testing::AssertionResult r = testing::check_torsion_model(NanAtFastSpin());
  ASSERT_FALSE(r);
  const std::string m = message(r);
  EXPECT_NE(m.find("finite_outputs: "), std::string::npos) << m;
  EXPECT_NE(m.find("finger_torque[1] = nan, expected finite"), std::string::npos) << m;
  EXPECT_EQ(m.find("finger_torque[0] = nan"), std::string::npos) << m;
}

std::shared_ptr<TorsionModel> plugin(const std::string& name) {
  return test::registry().create_as<TorsionModel>(
      PluginKind::Torsion, name, default_params(test::registry().find(PluginKind::Torsion, name).params));
}

TEST(TorsionKit, EachCheckRunsAloneAndTheClaimsDecideTheRest) {
  // The paper's Eq. (11) torsion claims no energy consistency: skipped, and listed.
  const auto paper = plugin("paper");
  const ::testing::AssertionResult all = testing::check_torsion_model(*paper);
  EXPECT_TRUE(all) << all.message();
  EXPECT_NE(message(all).find("skipped: energy_balance (not claimed)"), std::string::npos)
      << all.message();
  // Named alone, it runs anyway: the ΔJ_ω finger term does not balance.
  testing::KitOptions o;
  o.only = {"energy_balance"};
  const ::testing::AssertionResult eb = testing::check_torsion_model(*paper, o);
  ASSERT_FALSE(eb);
  EXPECT_NE(message(eb).find("1 of 1 checks failed"), std::string::npos) << eb.message();
  EXPECT_EQ(message(eb).find("passivity"), std::string::npos) << eb.message();
  // One check alone on a model that passes: it alone ran.
  o.only = {"passivity"};
  const ::testing::AssertionResult pv = testing::check_torsion_model(*plugin("paper-consistent"), o);
  EXPECT_TRUE(pv);
  EXPECT_NE(message(pv).find("checks run: passivity ("), std::string::npos) << pv.message();
  EXPECT_EQ(message(pv).find("energy_balance"), std::string::npos) << pv.message();
}

TEST(TorsionKit, TheStatesFollowTheModelAlongThePaperTrajectory) {
  // The replay integrates the model's own state: the paper's strain reaches
  // the torsion setpoint's scale (about π/4 of relative turn), the bounded
  // LuGre bristle stays within its edge.
  const auto& recs = testing::paper_trajectory();
  const testing::detail::Replay strain = testing::detail::replay(*plugin("spin-only"), recs);
  EXPECT_TRUE(strain.failures.empty());
  EXPECT_GT(strain.largest[0], 0.1);
  const auto lugre = plugin("lugre-spin");
  const testing::detail::Replay lr = testing::detail::replay(*lugre, recs);
  for (std::size_t k = 0; k < recs.size(); ++k) {
    double e[1];
    lugre->state_edges(recs[k].motion.at(0), e);
    EXPECT_LE(std::abs(lr.z[k][0]), e[0] * (1 + 1e-6)) << "t = " << recs[k].t;
  }
}

TEST(Kit, TheSeedComesFromTheEnvironment) {
  ::setenv("TORSIM_KIT_SEED", "4242", 1);
  EXPECT_EQ(testing::kit_seed(), 4242u);
  EXPECT_EQ(testing::KitOptions{}.seed, 4242u);
  ::unsetenv("TORSIM_KIT_SEED");
  EXPECT_EQ(testing::kit_seed(), 1u);
}

TEST(IntegratorKit, NamesTheFailingCheckAndRunsOneAlone) {
  auto euler = test::registry().create_as<Integrator>(
      PluginKind::Integrator, "euler",
      [] {
        ParamSet p = default_params(test::registry().find(PluginKind::Integrator, "euler").params);
        p.set("dt", 1e-3);
        return p;
      }());
  const ::testing::AssertionResult r = testing::check_integrator(*euler, {.accuracy = 1e-4, .adaptive = false, .only = {}});
  ASSERT_FALSE(r);
  EXPECT_NE(message(r).find("oscillator_accuracy: "), std::string::npos) << r.message();
  EXPECT_NE(message(r).find("skipped: nan_rejected (not an adaptive method)"), std::string::npos)
      << r.message();
  EXPECT_TRUE(testing::check_integrator(*euler, {.accuracy = 1e-4, .adaptive = false, .only = {"stop_honoured"}}));
}

/// RK4 at a fixed step that wrongly freezes the problem's quadratures (as
/// an implicit method would if it dropped their rows from its systems).
class FrozenQuadratures final : public Integrator {
  Outcome do_advance(OdeProblem& p, double& t, Eigen::VectorXd& y, double t_end) override {
    const Eigen::Index n = y.size(), live = n - p.quadratures();
    Eigen::VectorXd k1(n), k2(n), k3(n), k4(n), tmp(n);
    while (t < t_end) {
      const double h = std::min(1e-3, t_end - t);
      evaluate(p, t, y, k1);
      tmp = y + 0.5 * h * k1;
      evaluate(p, t + 0.5 * h, tmp, k2);
      tmp = y + 0.5 * h * k2;
      evaluate(p, t + 0.5 * h, tmp, k3);
      tmp = y + h * k3;
      evaluate(p, t + h, tmp, k4);
      y.head(live) += (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4).head(live);
      t = t_end - t <= h ? t_end : t + h;
      note_step(h);
      if (p.after_step(t, y) == OdeProblem::Verdict::Stop) return Outcome::Stopped;
    }
    return Outcome::Reached;
  }
};

TEST(IntegratorKit, CatchesAnIntegratorThatMishandlesTheDeclaredQuadratures) {
  FrozenQuadratures bad;
  const ::testing::AssertionResult r = testing::check_integrator(bad, {.accuracy = 1e-8, .adaptive = false, .only = {}});
  ASSERT_FALSE(r);
  EXPECT_NE(message(r).find("kinematic_pairs: 1 of 4 states\n    E(2 pi) = 0, expected 3.14159"), std::string::npos) << r.message();
  // Everything else it does right.
  EXPECT_TRUE(testing::check_integrator(bad, {.accuracy = 1e-8, .adaptive = false,
                                             .only = {"oscillator_accuracy", "stop_honoured"}}))
      << "the rest of the kit";
}

}  // namespace
}  // namespace torsim
