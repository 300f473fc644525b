// Friction demand on every run and the slipping tangential model on the hand
// (docs/model.md §8): what the rolling contact would need, that the slipping one
// tends to it, closes the energy audit, slips where the demand exceeds μ, and
// that bad friction input is refused with its key and line.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "support/support.hpp"
#include "torsim/error.hpp"
#include "study_file.hpp"

namespace torsim {
namespace {

std::size_t at(const RunResult& r, double t) {
  const auto it = std::lower_bound(r.time.begin(), r.time.end(), t - 1e-12);
  return static_cast<std::size_t>(it - r.time.begin());
}

const RunResult& rolling_paper() {
  static const RunResult r = [] {
    Simulation s = test::simulation("configs/paper-reference.yaml");
    return run_simulation(s);
  }();
  return r;
}

RunResult run(const std::string& config, const std::vector<std::string>& sets) {
  Simulation s = test::simulation(config, sets);
  return run_simulation(s);
}

TEST(FrictionDemand, RollingForceIsTheTangentialForceAndTheRatiosFollowTheirDefinitions) {
  const RunResult& r = rolling_paper();
  const double c = 3 * 3.14159265358979323846 / 16, mu = 1.0;  // paper.yaml's defaults
  EXPECT_DOUBLE_EQ(r.hand.friction_mu, mu);
  EXPECT_DOUBLE_EQ(r.hand.friction_c, c);
  for (const Sample& s : r.samples) {
    for (int i = 0; i < 2; ++i) {
      ASSERT_EQ(s.tangential_force[i], Eigen::Vector2d(s.lambda.segment<2>(2 * i)));
      const FrictionDemand d = friction_demand(s, i, r.hand);
      const double f = s.normal_force[i], a = d.patch_radius;
      EXPECT_NEAR(a * a, 0.015 * s.penetration[i], 1e-15);  // Hertz's radius with patch: hertz
      EXPECT_DOUBLE_EQ(d.tangential_ratio, s.tangential_force[i].norm() / f);
      EXPECT_DOUBLE_EQ(d.torsional_ratio, std::abs(s.spin_moment[i]) / (f * a));
      const double u =
          std::pow(d.tangential_ratio / mu, 2) + std::pow(d.torsional_ratio / (c * mu), 2);
      EXPECT_NEAR(d.utilization, u, 1e-12 * u);
      EXPECT_NEAR(d.mu_needed * d.mu_needed, d.utilization * mu * mu, 1e-12 * u);
      EXPECT_DOUBLE_EQ(d.rolling_ratio, s.tilt_moment[i].norm() / (f * a));
    }
  }
}

TEST(FrictionDemand, TheTiltMomentIsTheTorsionTorquesPartInTheContactPlane) {
  // tilt_moment + spin_moment r_X is the torsion model's whole torque on the
  // object: here from a state with every velocity non-zero, against the
  // torsion model called directly on what the hand gives it.
  Simulation sim = test::simulation("configs/paper-reference.yaml");
  const Eigen::VectorXd y = test::moving_state(sim, 3);
  Sample s;
  sim.hand->sample(sim.initial_setpoint, y, s);
  std::array<ContactState, 2> c;
  sim.hand->contact_states(sim.initial_setpoint, y, c);
  const auto torsion = sim.plugins.get<const TorsionModel>();
  for (int i = 0; i < 2; ++i) {
    std::vector<double> dz(static_cast<std::size_t>(sim.hand->layout().size_of(PluginKind::Torsion)));
    const TorsionModel::Result tr =
        torsion->evaluate(c[i], sim.hand->layout().states(PluginKind::Torsion, i, y), dz);
    const Vec3 whole = s.spin_moment[i] * c[i].normal + s.tilt_moment[i](0) * c[i].tangent_y +
                       s.tilt_moment[i](1) * c[i].tangent_z;
    EXPECT_LT((whole - tr.object_torque).norm(), 1e-15 * (1 + tr.object_torque.norm())) << i;
  }
}

TEST(PatchElasticity, TheConstantsFollowTheNormalLawAtTheOperatingPoint) {
  // lumped-quadratic f = k_f dr^2: k_n = 2 k_f dr_0 at dr_0 = sqrt(f_d/k_f);
  // Hertz's radius sqrt(r dr_0); G = k_n (1 - nu)/(4 a); Mindlin 8 G a/(2 - nu)
  // = 2 k_n (1 - nu)/(2 - nu); Lubkin 16 G a^3/3; and the run file has them.
  for (const char* patch : {"hertz", "uniform"}) {
    SCOPED_TRACE(patch);
    const RunResult r = run("configs/paper-reference.yaml", {"t_end=0", std::string("contact.friction.patch=") + patch,
                                                   "contact.friction.poisson=0.4"});
    const double kf = 2e5, dr0 = std::sqrt(0.5 / kf), rt = 0.015, nu = 0.4;
    const double a = std::string(patch) == "hertz" ? std::sqrt(rt * dr0) : std::sqrt(2 * rt * dr0 - dr0 * dr0);
    for (const ContactState::Elastic& e : r.elastic) {
      EXPECT_NEAR(e.normal_stiffness, 2 * kf * dr0, 1e-6 * 2 * kf * dr0);
      EXPECT_NEAR(e.patch_radius, a, 1e-9 * a);
      EXPECT_DOUBLE_EQ(e.poisson, nu);
      EXPECT_NEAR(e.shear_modulus, 2 * kf * dr0 * (1 - nu) / (4 * a), 1e-6 * e.shear_modulus);
      EXPECT_NEAR(e.mindlin(), 2 * 2 * kf * dr0 * (1 - nu) / (2 - nu), 1e-6 * e.mindlin());
      EXPECT_NEAR(e.lubkin(), 16 * e.shear_modulus * a * a * a / 3, 1e-12 * e.lubkin());
    }
  }
}

TEST(FrictionDemand, BeforeTheSetpointsMoveEachContactNeedsHalfTheWeightOverTheGraspForce) {
  const RunResult& r = rolling_paper();
  const double half_weight = 0.5 * 0.0021 * 9.81;
  const Sample& s = r.samples[at(r, 0.9)];
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(friction_demand(s, i, r.hand).tangential_ratio, half_weight / s.normal_force[i],
                2e-3 * half_weight / s.normal_force[i]);
}

TEST(FrictionDemand, ThePapersOwnAttitudeStepNeedsAFrictionCoefficientNearSeven) {
  const RunResult& r = rolling_paper();
  double worst = 0, t_worst = 0;
  for (std::size_t k = 0; k < r.samples.size(); ++k)
    for (int i = 0; i < 2; ++i)
      if (friction_demand(r.samples[k], i, r.hand).tangential_ratio > worst) {
        worst = friction_demand(r.samples[k], i, r.hand).tangential_ratio;
        t_worst = r.time[k];
      }
  EXPECT_GT(worst, 5.0);  // far beyond silicone's μ ≈ 0.5–1.2
  EXPECT_NEAR(t_worst, 3.0, 0.05);
}

TEST(FrictionDemand, OnlyReportsTheRollingModelDoesNotDependOnMu) {
  const RunResult a = run("configs/paper-reference.yaml", {"t_end=3.2", "contact.friction.mu=0.5"});
  const RunResult b = run("configs/paper-reference.yaml", {"t_end=3.2", "contact.friction.mu=2"});
  ASSERT_EQ(a.final_state.size(), b.final_state.size());
  EXPECT_EQ(a.final_state, b.final_state);  // bit for bit
  const Sample& s = a.samples[at(a, 3.01)];
  const Sample& q = b.samples[at(b, 3.01)];
  const double us = friction_demand(s, 0, a.hand).utilization;
  EXPECT_NEAR(us, 16 * friction_demand(q, 0, b.hand).utilization, 1e-9 * us);
  EXPECT_GT(us, 1);  // μ = 0.5 would slip here
}

// The slipping model tends to rolling as its bristles stiffen (μ large, so
// nothing slips): object pose and joint angles at t = 2, 4, 6, 8, 10 s.
TEST(ElastoPlasticHand, ConvergesToRollingAsTheTangentialStiffnessGrows) {
  // Where no bound binds (μ = 1000, the rolling arm lifted) the patch is
  // elastic, and it tends to the rolling contact at first order in 1/k_t.
  // (paper-consistent: with a slipping patch the strain's moment reaches the
  // finger as J_ωᵀ W, the consistent form.)
  const RunResult ref = run("configs/paper-consistent.yaml", {});
  ASSERT_EQ(ref.status, RunStatus::Ok) << ref.status_message;
  std::vector<double> err;
  for (double k : {1e3, 1e4, 1e5}) {
    const double b = 0.2 * std::sqrt(k / 2000);  // the same damping ratio
    const RunResult r = run("configs/paper-consistent.yaml",
                            {"contact.tangential={plugin: elasto-plastic, params: {stiffness: " +
                                 std::to_string(k) + ", damping: " + std::to_string(b) +
                                 ", rolling_arm: 1e6}}",
                             "contact.friction.mu=1000"});
    ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
    double e = 0;
    for (double t : {2.0, 4.0, 6.0, 8.0, 10.0}) {
      const Sample& s = r.samples[at(r, t)];
      const Sample& q = ref.samples[at(ref, t)];
      e = std::max(e, (s.x - q.x).norm() / 0.01);  // position on the 10 mm scale of the moves
      e = std::max(e, (s.quat - q.quat).norm());
      for (int i = 0; i < 2; ++i) e = std::max(e, (s.q[i] - q.q[i]).norm());
    }
    err.push_back(e);
  }
  // First order in 1/k_t: a decade of stiffness buys (nearly) a decade of accuracy.
  for (std::size_t i = 1; i < err.size(); ++i)
    EXPECT_LT(err[i], 0.2 * err[i - 1]) << "k_t step " << i << ": " << err[i - 1] << " -> " << err[i];
  EXPECT_LT(err.back(), 2e-3);
}

/// The worst friction utilization and rolling ratio over a run's samples in
/// contact (a run that loses contact ends at a sample out of it).
std::pair<double, double> worst_demand(const RunResult& r) {
  double s = 0, roll = 0;
  for (const Sample& x : r.samples)
    for (int i = 0; i < 2; ++i) {
      if (!(x.penetration[i] > 0)) continue;
      const FrictionDemand d = friction_demand(x, i, r.hand);
      s = std::max(s, d.utilization);
      roll = std::max(roll, d.rolling_ratio);
    }
  return {s, roll};
}

TEST(ElastoPlasticHand, StaysWithinItsSurfacesAtEverySampleAndTheAuditCloses) {
  // The carried pair on or inside the friction ellipse and the in-plane
  // moment within f a, at every sample, steps (the grasp may be lost) and
  // ramps, collapsing f included; the audit closes with the consistent strain.
  struct Case {
    const char* config;
    const char* mu;
  };
  for (const Case& c : {Case{"configs/paper-ramps.yaml", "0.3"}, Case{"configs/paper-reference.yaml", "0.5"},
                        Case{"configs/paper-reference.yaml", "2"}, Case{"configs/paper-consistent.yaml", "1"},
                        Case{"configs/paper-slip.yaml", "1"}}) {
    SCOPED_TRACE(std::string(c.config) + ", mu = " + c.mu);
    const RunResult r = run(c.config, {"contact.tangential.plugin=elasto-plastic",
                                       std::string("contact.friction.mu=") + c.mu});
    ASSERT_TRUE(r.status == RunStatus::Ok || r.status == RunStatus::ContactLost) << r.status_message;
    const auto [s, roll] = worst_demand(r);
    EXPECT_LE(s, 1 + 1e-6);
    EXPECT_LE(roll, 1 + 1e-6);
    EXPECT_GT(std::max(s, roll), 0.999) << "the patch must have reached a bound";
    if (std::string(c.config) == "configs/paper-consistent.yaml") {
      EXPECT_LT(r.max_audit_residual, 1e-10 * r.initial_energy);
    }
  }
  for (const Case& c : {Case{"configs/paper-ramps.yaml", "0.3"}, Case{"configs/paper-reference.yaml", "2"},
                        Case{"configs/paper-consistent.yaml", "1"}}) {  // the exact surface, uniform and Hertz
    for (const char* patch : {"hertz", "uniform"}) {
      SCOPED_TRACE(std::string(c.config) + ", mu = " + c.mu + ", exact surface, " + patch);
      const RunResult r = run(c.config, {"contact.tangential.plugin=elasto-plastic",
                                         "contact.tangential.params.limit_surface=exact",
                                         std::string("contact.friction.patch=") + patch,
                                         std::string("contact.friction.mu=") + c.mu});
      ASSERT_TRUE(r.status == RunStatus::Ok || r.status == RunStatus::ContactLost) << r.status_message;
      const auto [s, roll] = worst_demand(r);
      EXPECT_LE(s, 1 + 1e-6);  // the ellipse's measure: the exact surface lies inside it
      EXPECT_LE(roll, 1 + 1e-6);
      double sliding = 0;
      for (const Sample& x : r.samples)
        for (int i = 0; i < 2; ++i) sliding += x.patch[i].sliding;
      EXPECT_GT(sliding, 0) << "the pair must have reached its surface";
      if (std::string(c.config) == "configs/paper-consistent.yaml") {
        EXPECT_LT(r.max_audit_residual, 1e-10 * r.initial_energy);
      }
    }
  }
  for (const char* mu : {"0.3", "1", "10"}) {  // the consistent strain with ramps: the grasp holds
    const RunResult r = run("configs/paper-ramps.yaml",
                            {test::kReferenceIntegrator, "contact.torsion.plugin=paper-consistent",
                             "contact.tangential.plugin=elasto-plastic",
                             std::string("contact.friction.mu=") + mu});
    ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
    EXPECT_LT(r.max_audit_residual, 1e-10 * r.initial_energy) << "mu = " << mu;
  }
}

TEST(ElastoPlasticHand, Radau5EndsItsStepsAtTheSlidersSwitchesAndReachesTheReference) {
  // The sliders' laws are continuous but not smooth where they switch;
  // radau5 holds each on a branch for a step and ends the step at the switch
  // (integrator.hpp), so that no step straddles a kink: every stick→slip
  // transition the samples show is a located switch, and the run meets its
  // tolerance against a tight explicit reference that steps across them.
  const std::vector<std::string> slip = {"contact.tangential.plugin=elasto-plastic",
                                         "contact.friction.mu=1"};
  auto with = [&](const std::string& integ) {
    auto o = slip;
    o.push_back(integ);
    return run("configs/paper-ramps.yaml", o);
  };
  const RunResult ref = with("integrator={plugin: dopri5, params: {rtol: 1e-10, atol: 1e-12}}");
  const RunResult r = with("integrator={plugin: radau5, params: {rtol: 1e-6, atol: 1e-9}}");
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  ASSERT_EQ(ref.status, RunStatus::Ok) << ref.status_message;
  EXPECT_EQ(ref.stats.events, 0);  // dopri5 locates nothing
  long transitions = 0;
  for (int i = 0; i < 2; ++i) transitions += r.patch[static_cast<std::size_t>(i)].slips;
  EXPECT_GT(transitions, 0);
  EXPECT_GE(r.stats.events, 2 * transitions) << "each slip starts and ends at a switch";
  const Eigen::VectorXd d = r.final_state - ref.final_state;
  EXPECT_LT(d.head<StateLayout::base>().lpNorm<Eigen::Infinity>(),
            1e-6 * ref.final_state.head<StateLayout::base>().lpNorm<Eigen::Infinity>());
}

TEST(ElastoPlasticHand, TheBoundedPatchDepartsFromRollingWhereTheTiltDemandExceedsIt) {
  // paper-consistent with ramps: the rolling contact needs a rolling ratio
  // above 1 most of the time. With μ = 1000 (no friction bound) the patch
  // still bounds the in-plane moment: it tilts, relieves that part of the
  // strain, and the run departs from rolling by far more than the elastic
  // patch's 1/k_t error.
  const std::vector<std::string> ramps = {"contact.torsion.plugin=paper-consistent"};
  const RunResult ref = run("configs/paper-ramps.yaml", ramps);
  std::vector<std::string> sets = ramps;
  sets.push_back("contact.tangential.plugin=elasto-plastic");
  sets.push_back("contact.friction.mu=1000");
  const RunResult r = run("configs/paper-ramps.yaml", sets);
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  EXPECT_GT(worst_demand(ref).second, 5.0);
  EXPECT_LE(worst_demand(r).second, 1 + 1e-6);
  double tilting = 0, strain_ref = 0, strain = 0;
  for (const Sample& x : r.samples)
    for (int i = 0; i < 2; ++i) tilting += x.patch[i].tilting;
  for (int i = 0; i < 2; ++i) {
    strain_ref += ref.final_sample.strain_energy[i];
    strain += r.final_sample.strain_energy[i];
  }
  EXPECT_GT(tilting / (2.0 * r.samples.size()), 0.1) << "the patch tilts much of the time";
  EXPECT_LT(strain, 0.8 * strain_ref) << "the strain it cannot carry is relieved";
  EXPECT_GT((r.final_sample.x - ref.final_sample.x).norm() / 0.01, 1e-2);
}

TEST(PatchTotals, ASlippingPatchIsAboveItsLimitExactlyWhileItSlides) {
  // The study metric time_above_limit_i (s at 1 or above) is, for the
  // slipping patch, the time its friction pair is on its surface: the carried
  // pair sits at s = 1 to its rounding, which must count.
  const RunResult r = run("configs/paper-ramps.yaml", {"contact.tangential.plugin=elasto-plastic",
                                                      "contact.friction.mu=0.3"});
  ASSERT_EQ(r.status, RunStatus::Ok) << r.status_message;
  const std::map<std::string, double> m = study_detail::metrics(r);
  for (int i = 0; i < 2; ++i) {
    const double sliding = r.patch[static_cast<std::size_t>(i)].sliding_time;
    EXPECT_GT(sliding, 0.1) << "finger " << i + 1;
    EXPECT_NEAR(m.at("time_above_limit_" + std::to_string(i + 1)), sliding, 1e-12)
        << "finger " << i + 1;
  }
}

TEST(PatchTotals, AreTheSamplesSlipIntegratedOverTheRunAndZeroForRolling) {
  // μ = 0.5: the patch slips at the attitude step. The sliding time lies
  // between the output intervals that slide at both ends and those that slide
  // at either; each stick → slide transition between samples is one slip; the
  // slide distance and slip angles are the samples' rates integrated.
  const RunResult r = run("configs/paper-reference.yaml", {"contact.tangential.plugin=elasto-plastic",
                                                 "contact.friction.mu=0.5", "t_end=4"});
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE("finger " + std::to_string(i + 1));
    double both = 0, either = 0, distance = 0, spin = 0, tilt = 0;
    long starts = 0;
    for (std::size_t k = 1; k < r.samples.size(); ++k) {
      const PatchReport &a = r.samples[k - 1].patch[i], &b = r.samples[k].patch[i];
      const double h = r.time[k] - r.time[k - 1];
      if (a.sliding && b.sliding) both += h;
      if (a.sliding || b.sliding) either += h;
      if (!a.sliding && b.sliding) ++starts;
      distance += 0.5 * h * (a.slide_speed + b.slide_speed);
      spin += 0.5 * h * (std::abs(r.samples[k - 1].spin_slip[i]) + std::abs(r.samples[k].spin_slip[i]));
      tilt += 0.5 * h * (a.tilt_slip + b.tilt_slip);
    }
    const PatchTotals& p = r.patch[i];
    EXPECT_GT(p.sliding_time, 0.0);
    EXPECT_GE(p.sliding_time, both - 1e-12);
    EXPECT_LE(p.sliding_time, either + 1e-12);
    EXPECT_EQ(p.slips, starts);
    EXPECT_GE(p.slips, 1);
    EXPECT_NEAR(p.slide_distance, distance, 1e-12 + 1e-12 * distance);
    EXPECT_NEAR(p.spin_slip_angle, spin, 1e-12 + 1e-12 * spin);
    EXPECT_NEAR(p.tilt_slip_angle, tilt, 1e-12 + 1e-12 * tilt);
    EXPECT_LE(p.sliding_time, r.time.back());
  }
  for (const PatchTotals& p : rolling_paper().patch) {
    EXPECT_EQ(p.sliding_time, 0.0);
    EXPECT_EQ(p.tilting_time, 0.0);
    EXPECT_EQ(p.slide_distance, 0.0);
    EXPECT_EQ(p.spin_slip_angle, 0.0);
    EXPECT_EQ(p.slips, 0);
  }
}

TEST(ElastoPlasticHand, WithMuOneHalfTheContactSlipsAtTheAttitudeStep) {
  const RunResult r = run("configs/paper-reference.yaml", {"contact.tangential.plugin=elasto-plastic",
                                                 "contact.friction.mu=0.5", "t_end=4"});
  double first_limit = -1, slip = 0;
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const Sample& s = r.samples[k];
    for (int i = 0; i < 2; ++i) {
      if (first_limit < 0 && friction_demand(s, i, r.hand).utilization >= 0.999)
        first_limit = r.time[k];
      slip = std::max(slip, std::abs(s.spin_slip[i]) + s.slip_velocity[i].norm());
    }
  }
  EXPECT_GE(first_limit, 3.0);  // not before the attitude step ...
  EXPECT_LT(first_limit, 3.05);  // ... at it
  EXPECT_GT(slip, 1e-2);         // and the patch slips: recorded in the samples
}

std::string error_of(const std::vector<std::string>& sets) {
  try {
    test::load("configs/paper-reference.yaml", sets);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}

using test::expect_contains;

TEST(FrictionConfig, MuMustBePositive) {
  for (const char* v : {"0", "-1"}) {
    const std::string m = error_of({std::string("contact.friction.mu=") + v});
    expect_contains(m, "contact.friction.mu");
    expect_contains(m, "is out of range (0, 1e+06]");
  }
}

TEST(FrictionConfig, ErrorsInAFileNameTheLine) {
  std::ifstream in(test::source_path("configs/paper.yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string anchor = "  stabilization: 1000";
  const auto where = text.find(anchor);
  ASSERT_NE(where, std::string::npos);
  const int line =
      1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(where), '\n'));
  auto load_with = [&](const std::string& block) {
    std::string t = text;
    t.insert(where, block);
    try {
      load_config_text(t, "bad.yaml", {}, test::registry());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    ADD_FAILURE() << "accepted";
    return std::string();
  };
  std::string m = load_with("  friction: {mu: 0}\n");
  expect_contains(m, "bad.yaml:" + std::to_string(line) + ":");
  expect_contains(m, "contact.friction.mu");
  m = load_with("  tangential: {plugin: sliding}\n");
  expect_contains(m, "bad.yaml:" + std::to_string(line) + ":");
  expect_contains(m, "unknown tangential plugin 'sliding'");
  expect_contains(m, "elasto-plastic");
  expect_contains(m, "rolling");
  // A slipping patch with a torsion model that is itself a patch friction law.
  std::string t2 = text;
  const std::string paper_plugin = "plugin: paper                # Eqs. (9)-(13) as printed";
  t2.replace(t2.find(paper_plugin), paper_plugin.size(), "plugin: lugre-spin\n    params: {}");
  // drop the paper's params block of the torsion model
  const auto p0 = t2.find("    params:\n      k_omega: 100");
  const auto p1 = t2.find("  stabilization");
  t2.erase(p0, p1 - p0);
  const auto w2 = t2.find("  stabilization");
  const int line2 =
      1 + static_cast<int>(std::count(t2.begin(), t2.begin() + static_cast<long>(w2), '\n'));
  t2.insert(w2, "  tangential:\n    plugin: elasto-plastic\n");
  try {
    load_config_text(t2, "bad.yaml", {}, test::registry());
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    m = e.what();
  }
  expect_contains(m, "bad.yaml:" + std::to_string(line2 + 1) + ":");
  expect_contains(m, "contact.tangential.plugin");
  expect_contains(m, "'lugre-spin' is itself a friction law of the patch");
}

TEST(FrictionConfig, TheResolvedConfigRecordsTheFrictionBudget) {
  const RunConfig c = test::load("configs/paper-reference.yaml", {"contact.friction={mu: 0.7, patch: uniform}"});
  EXPECT_DOUBLE_EQ(c.hand.friction_mu, 0.7);
  EXPECT_DOUBLE_EQ(c.hand.friction_c, 2.0 / 3.0);
  const std::string y = to_yaml(c);
  expect_contains(y, "friction:");
  expect_contains(y, "patch: uniform");
  expect_contains(y, "tangential:");
  EXPECT_DOUBLE_EQ(test::load("configs/paper-reference.yaml").hand.friction_mu, 1.0);
}

}  // namespace
}  // namespace torsim
