// Tangential model elasto-plastic: the friction law alone, on a free rigid
// disk pressed on a fixed plane (not the hand), and the plugin test kit.
//
// The disk (mass m, spin inertia J = m a²/2 about the normal) slides with
// velocity v and spins at rate ω on its patch of radius a under a constant
// normal force f. The patch's spin elasticity, which in the hand is the
// torsion model's strain, is a torsional spring k_φ with a damper b_φ in
// series with the patch: θ̇_e = ω − σ_n, M_e = k_φ θ_e. The disk feels the
// carried −F and −W·n.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "support/patch_integrals.hpp"
#include "support/support.hpp"
#include "torsim/tangential_model.hpp"
#include "torsim/testing/model_checks.hpp"

namespace torsim {
namespace {

std::shared_ptr<TangentialModel> model(const std::map<std::string, double>& reals = {},
                                       const std::string& surface = "ellipse") {
  ParamSet p =
      default_params(test::registry().find(PluginKind::Tangential, "elasto-plastic").params);
  for (const auto& [k, v] : reals) p.set(k, v);
  p.set("limit_surface", surface);
  return test::registry().create_as<TangentialModel>(PluginKind::Tangential, "elasto-plastic", p);
}

struct Disk {
  double m = 0.01, a = 0.005, f = 0.1, mu = 0.5, c = 2.0 / 3.0;  // uniform pressure (Farkas)
  double kappa = 0;                                              // its exponent
  double k_phi = 1;                                              // spin spring [N m/rad]
  double b_phi = 1e-6;                                           // its damper [N m s/rad]
  double J() const { return 0.5 * m * a * a; }
  double F_max() const { return mu * f; }
  double M_max() const { return c * mu * f * a; }
};

/// State: v (2), ω, z_Y, z_Z (the model's), θ_e (the spring in series).
using State = std::array<double, 6>;

struct Trace {
  double t_slide = -1, t_spin = -1;  ///< first times |v| < 1 % v0 and |ω| < 1 % ω0
  double max_eta = 0;                ///< worst |η| of the carried friction pair
  double energy_error = 0;           ///< max |E + D − E0| / E0
  double ratio = 0;                  ///< |v|/(a ω) when |v| and a|ω| last both exceeded 5 % of their start
  double ratio_1 = 0;                ///< the same at 1 %
};

Trace run_disk(const TangentialModel& law, const Disk& d, double v0, double w0, double t_end,
               double dt = 1e-7) {  // 1e-7 resolves the bristles' loading, F_max/(k_t v0) = 5 µs
  ContactState c;
  c.normal_force = d.f;
  c.mu = d.mu;
  c.patch_c = d.c;
  c.patch_exponent = d.kappa;
  c.patch_radius = d.a;
  c.strain_stiffness = d.k_phi;  // a spin spring: no tilt stiffness
  c.strain_damping = d.b_phi;
  const Vec3 n = c.normal;
  auto rhs = [&](const State& y, State& dy, double* dissipation, double* eta) {
    c.slip_velocity = Eigen::Vector2d(y[0], y[1]);
    c.spin = y[2];
    c.rotation_rate = y[2] * n;
    c.strain_moment = d.k_phi * y[5] * n;
    std::array<double, 2> z{y[3], y[4]}, dz{};
    const TangentialModel::Result r = law.evaluate(c, z, dz);
    const double Wn = n.dot(r.moment);
    dy[0] = -r.force(0) / d.m;
    dy[1] = -r.force(1) / d.m;
    dy[2] = -Wn / d.J();
    dy[3] = dz[0];
    dy[4] = dz[1];
    dy[5] = y[2] - n.dot(r.slip_rotation);
    if (dissipation) *dissipation = r.dissipation;
    if (eta)  // the pair the patch carries, dampers included
      *eta = std::sqrt(r.force.squaredNorm() / (d.F_max() * d.F_max()) + std::pow(Wn / d.M_max(), 2));
    return r.energy;
  };
  State y{v0, 0, w0, 0, 0, 0};
  auto energy = [&](const State& s, double stored) {
    return 0.5 * d.m * (s[0] * s[0] + s[1] * s[1]) + 0.5 * d.J() * s[2] * s[2] +
           0.5 * d.k_phi * s[5] * s[5] + stored;
  };
  State k1, k2, k3, k4, tmp;
  double D1, D2, D3, D4, dissipated = 0;
  Trace tr;
  const double E0 = energy(y, 0);
  for (double t = 0; t < t_end; t += dt) {
    double eta = 0;
    const double stored = rhs(y, k1, &D1, &eta);
    tr.max_eta = std::max(tr.max_eta, eta);
    tr.energy_error = std::max(tr.energy_error, std::abs(energy(y, stored) + dissipated - E0) / E0);
    const double speed = std::hypot(y[0], y[1]);
    if (tr.t_slide < 0 && v0 > 0 && speed < 0.01 * v0) tr.t_slide = t;
    if (tr.t_spin < 0 && w0 > 0 && std::abs(y[2]) < 0.01 * w0) tr.t_spin = t;
    if (speed > 0.05 * v0 && std::abs(y[2]) > 0.05 * w0) tr.ratio = speed / (d.a * std::abs(y[2]));
    if (speed > 0.01 * v0 && std::abs(y[2]) > 0.01 * w0) tr.ratio_1 = speed / (d.a * std::abs(y[2]));
    for (int i = 0; i < 6; ++i) tmp[i] = y[i] + 0.5 * dt * k1[i];
    rhs(tmp, k2, &D2, nullptr);
    for (int i = 0; i < 6; ++i) tmp[i] = y[i] + 0.5 * dt * k2[i];
    rhs(tmp, k3, &D3, nullptr);
    for (int i = 0; i < 6; ++i) tmp[i] = y[i] + dt * k3[i];
    rhs(tmp, k4, &D4, nullptr);
    for (int i = 0; i < 6; ++i) y[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    dissipated += dt / 6 * (D1 + 2 * D2 + 2 * D3 + D4);
  }
  return tr;
}

// Stiff bristles and small dampers (their relaxation time 1 µs): the law
// itself, close to rigid Coulomb.
std::shared_ptr<TangentialModel> stiff_law(const std::string& surface = "ellipse") {
  return model({{"stiffness", 1e5}, {"damping", 0}, {"min_relaxation", 1e-6}}, surface);
}

// Stiffer still, for the slip ratio near the stop: the springs follow the
// slider down to |v| ≈ μ f/√(k_t m) and |ω| ≈ M_max/√(k_φ J), 0.25 % of the
// start here (with k_φ = 100 N·m/rad).
std::shared_ptr<TangentialModel> rigid_law(const std::string& surface) {
  return model({{"stiffness", 1e7}, {"damping", 0}, {"min_relaxation", 1e-6}}, surface);
}
Disk rigid_disk_springs() {
  Disk d;
  d.k_phi = 100;
  return d;
}

TEST(ElastoPlasticDisk, PureSlidingDeceleratesAtTheCoulombRate) {
  const Disk d;
  const double v0 = 0.1, t_coulomb = d.m * v0 / d.F_max();  // 0.02 s
  const Trace tr = run_disk(*stiff_law(), d, v0, 0, 1.3 * t_coulomb);
  ASSERT_GT(tr.t_slide, 0);
  // |v| < 1 % v0 is reached 1 % before the rigid stop; the bristle adds
  // its loading time F_max/(k v0) (5e-4 s here: 2.5 %).
  EXPECT_NEAR(tr.t_slide / t_coulomb, 0.99, 0.03);
}

TEST(ElastoPlasticDisk, PureSpinningDeceleratesAtTheCoulombRate) {
  const Disk d;
  const double w0 = 20, t_coulomb = d.J() * w0 / d.M_max();  // 0.015 s
  const Trace tr = run_disk(*stiff_law(), d, 0, w0, 1.3 * t_coulomb);
  ASSERT_GT(tr.t_spin, 0);
  EXPECT_NEAR(tr.t_spin / t_coulomb, 0.99, 0.03);
}

// Farkas, Bartels, Unger & Wolf (PRL 90, 248302, 2003): with Coulomb friction
// over the patch, a disk that slides and spins at once stops sliding and
// spinning at the same instant, whatever the initial ratio, and later than
// either motion alone would.
TEST(ElastoPlasticDisk, SlidingAndSpinningStopAtTheSameInstant) {
  const Disk d;
  for (const auto& [v0, w0] : {std::pair{0.1, 20.0}, std::pair{0.1, 60.0}, std::pair{0.3, 20.0}}) {
    const double t_slide_alone = d.m * v0 / d.F_max(), t_spin_alone = d.J() * w0 / d.M_max();
    const Trace tr = run_disk(*stiff_law(), d, v0, w0, 2 * (t_slide_alone + t_spin_alone));
    ASSERT_GT(tr.t_slide, 0) << "v0 = " << v0 << ", w0 = " << w0;
    ASSERT_GT(tr.t_spin, 0) << "v0 = " << v0 << ", w0 = " << w0;
    const double t_stop = std::max(tr.t_slide, tr.t_spin);
    EXPECT_LT(std::abs(tr.t_slide - tr.t_spin), 0.03 * t_stop)
        << "v0 = " << v0 << ", w0 = " << w0 << ": slide stops at " << tr.t_slide
        << " s, spin at " << tr.t_spin << " s";
    // Uncoupled laws would stop them apart (by ≥ 20 % here) ...
    EXPECT_GT(std::abs(t_slide_alone - t_spin_alone), 0.2 * std::max(t_slide_alone, t_spin_alone));
    // ... and sooner: the shared budget lowers both decelerations.
    EXPECT_GT(t_stop, std::max(t_slide_alone, t_spin_alone));
  }
}

TEST(ElastoPlasticDisk, FrictionPairNeverLeavesTheLimitSurface) {
  const Disk d;
  for (const auto& [v0, w0] : {std::pair{0.1, 20.0}, std::pair{0.3, 5.0}, std::pair{0.01, 60.0}}) {
    const Trace tr = run_disk(*stiff_law(), d, v0, w0, 0.06);
    EXPECT_LE(tr.max_eta, 1 + 1e-6) << "v0 = " << v0 << ", w0 = " << w0;
    EXPECT_GT(tr.max_eta, 0.999) << "the disk must have slid on the surface";
  }
}

TEST(ElastoPlasticDisk, EnergyIsStoredOrDissipatedNeverCreated) {
  const Disk d;
  const Trace tr = run_disk(*model({{"stiffness", 1e5}, {"damping", 0.01}, {"min_relaxation", 1e-7}}),
                            d, 0.1, 20, 0.05);
  EXPECT_LT(tr.energy_error, 1e-8);
}

// The exact uniform-pressure surface on the free disk (Farkas, Bartels, Unger
// & Wolf, PRL 90, 248302, 2003): sliding and spinning stop together, at the
// times an independent integration of the patch integral gives, and the slip
// ratio v/(aω) tends to 0.653. The patch integral there is its definition by
// quadrature (not the plugin's table), the disk rigid.
std::array<double, 2> uniform_patch_integrals(double eps) {
  return test::patch_integrals(0, eps, 100, 200);
}

struct Stops {
  double t_slide = -1, t_spin = -1;  ///< first times v < 1 % v0 and ω < 1 % ω0
  double ratio_1 = 0;                ///< v/(aω) at the first of them
};

/// The rigid disk under the patch integral: m v̇ = −μ f F̂(ε), J ω̇ = −μ f a M̂(ε),
/// ε = v/(aω) (RK4).
Stops rigid_disk(const Disk& d, double v0, double w0) {
  double v = v0, w = w0, t = 0;
  const double dt = 5e-5;
  auto rhs = [&](double vv, double ww, double& dv, double& dw) {
    const auto I = uniform_patch_integrals(ww > 0 ? vv / (d.a * ww) : 1e300);
    dv = vv > 0 ? -d.mu * d.f * I[0] / d.m : 0;
    dw = ww > 0 ? -d.mu * d.f * d.a * I[1] / d.J() : 0;
  };
  Stops s;
  while (s.t_slide < 0 || s.t_spin < 0) {
    double k1v, k1w, k2v, k2w, k3v, k3w, k4v, k4w;
    rhs(v, w, k1v, k1w);
    rhs(v + 0.5 * dt * k1v, w + 0.5 * dt * k1w, k2v, k2w);
    rhs(v + 0.5 * dt * k2v, w + 0.5 * dt * k2w, k3v, k3w);
    rhs(v + dt * k3v, w + dt * k3w, k4v, k4w);
    const double vn = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v),
                 wn = w + dt / 6 * (k1w + 2 * k2w + 2 * k3w + k4w);
    if (s.ratio_1 == 0 && (vn < 0.01 * v0 || wn < 0.01 * w0)) s.ratio_1 = v / (d.a * w);
    if (s.t_slide < 0 && vn < 0.01 * v0) s.t_slide = t + dt * (v - 0.01 * v0) / (v - vn);
    if (s.t_spin < 0 && wn < 0.01 * w0) s.t_spin = t + dt * (w - 0.01 * w0) / (w - wn);
    v = std::max(vn, 0.0);
    w = std::max(wn, 0.0);
    t += dt;
  }
  return s;
}

TEST(ElastoPlasticDisk, OnTheExactSurfaceSlidingAndSpinningStopWhenThePatchIntegralSays) {
  const Disk d = rigid_disk_springs();
  for (const auto& [v0, w0] : {std::pair{0.1, 20.0}, std::pair{0.1, 60.0}, std::pair{0.3, 20.0}}) {
    SCOPED_TRACE("v0 = " + std::to_string(v0) + ", w0 = " + std::to_string(w0));
    const Stops ref = rigid_disk(d, v0, w0);
    const Trace tr = run_disk(*rigid_law("exact"), d, v0, w0, 1.03 * std::max(ref.t_slide, ref.t_spin), 5e-7);
    ASSERT_GT(tr.t_slide, 0);
    ASSERT_GT(tr.t_spin, 0);
    EXPECT_NEAR(tr.t_slide / ref.t_slide, 1, 0.005);
    EXPECT_NEAR(tr.t_spin / ref.t_spin, 1, 0.005);
    // together: within 1.2 % at the 1 % thresholds (the rigid disk's own gap)
    EXPECT_LT(std::abs(tr.t_slide - tr.t_spin), 0.012 * std::max(tr.t_slide, tr.t_spin));
    EXPECT_NEAR(tr.ratio_1 / ref.ratio_1, 1, 0.01) << "the slip ratio's path, at 1 % of the start";
    EXPECT_LE(tr.max_eta, 1 + 1e-6);  // inside the ellipse, which contains the exact surface
  }
}

TEST(ElastoPlasticDisk, TheExactUniformSurfacesSlipRatioTendsToFarkassValue) {
  // ε* = 0.653, where F̂(ε) = 2 ε M̂(ε) (limit_surface_test: the surface's
  // fixed point of a homogeneous disk, J = m a²/2).
  // The disk started at ε* stays there; started either side it moves towards it.
  const Disk d = rigid_disk_springs();
  static_assert(sizeof(Disk) > 0);
  const Trace at = run_disk(*rigid_law("exact"), d, 0.653 * d.a * 20, 20, 0.03, 5e-7);
  EXPECT_NEAR(at.ratio_1, 0.653, 0.01 * 0.653);
  for (const double eps0 : {0.3, 1.5}) {
    const Trace tr = run_disk(*rigid_law("exact"), d, eps0 * d.a * 20, 20, 0.06, 5e-7);
    EXPECT_LT(std::abs(tr.ratio_1 - 0.653), 0.5 * std::abs(eps0 - 0.653)) << "from " << eps0;
  }
  // The ellipse has no such point unless c² = 1/2: with c = 2/3 it drives the
  // ratio towards 0 (0.653 → 0.39 by 1 % of the start) and stops the disk up
  // to 7 % before the patch integral does (docs/model.md §8.4).
  const Trace el = run_disk(*rigid_law("ellipse"), d, 0.653 * d.a * 20, 20, 0.03, 5e-7);
  EXPECT_LT(el.ratio_1, 0.7 * 0.653);
}

// A contact whose friction pair and in-plane moment both grow with s: the
// bristles z = s z₁, the strain's moment s M₁ (spin and tilt parts).
struct Scaled {
  ContactState c;
  std::array<double, 2> z1{1.2e-5, -0.7e-5};
  Vec3 M1{2e-5, 1.5e-5, -1e-5};
  ContactState at(double s) const {
    ContactState x = c;
    x.strain_moment = s * M1;
    return x;
  }
  std::array<double, 2> z(double s) const { return {s * z1[0], s * z1[1]}; }
};
Scaled scaled_contact() {
  Scaled k;
  k.c.normal_force = 0.1;
  k.c.mu = 0.5;
  k.c.patch_radius = 0.005;
  k.c.strain_stiffness = k.c.tilt_stiffness = 0.01;
  k.c.strain_damping = k.c.tilt_damping = 1e-6;
  k.c.slip_velocity = Eigen::Vector2d(1e-3, -2e-3);
  k.c.rotation_rate = Vec3(0.05, 0.02, -0.03);
  k.c.spin = k.c.normal.dot(k.c.rotation_rate);
  return k;
}

/// How far the carried friction pair (F/μf, M/μfa) lies outside the exact
/// surface of pressure exponent κ, by the independent quadrature: M less the
/// surface's M̂ at the slip ratio where F̂ = F (0 on it).
double off_exact_surface(double F, double M, double kappa) {
  double lo = 0, hi = 1e3;  // F̂ rises with the slip ratio ε = v/(aω)
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (test::patch_integrals(kappa, mid, 300, 300)[0] < F ? lo : hi) = mid;
  }
  return M - test::patch_integrals(kappa, 0.5 * (lo + hi), 300, 300)[1];
}

TEST(ElastoPlastic, EachLawsTwoBranchesMeetOnItsSwitchingSurface) {
  // The branches an integrator holds for a step are continuous across the
  // surface where the law switches (f is continuous, only not smooth there),
  // and the branch held beyond it is the one continued: 10 % beyond, the
  // stick branch carries the trial wrench, outside the limit surface; 10 %
  // inside, the slip branch still holds the wrench on the surface (a slip of
  // the other sign), where unheld it sticks inside. On the ellipse and on
  // the exact surface (Hertz's pressure, checked by the independent quadrature).
  for (const char* surface : {"ellipse", "exact"}) {
    SCOPED_TRACE(surface);
    const bool exact = std::string(surface) == "exact";
    const auto law = model({}, surface);
    ASSERT_EQ(law->switches(), 2);  // the friction pair, the rolling slider
    const Scaled k = scaled_contact();
    for (int j = 0; j < 2; ++j) {
      SCOPED_TRACE("law " + std::to_string(j));
      auto g = [&](double s) {
        std::array<double, 2> zd{};
        return law->evaluate(k.at(s), k.z(s), zd).switching[static_cast<std::size_t>(j)];
      };
      double lo = 1e-3, hi = 1e3;
      ASSERT_LT(g(lo), 0);
      ASSERT_GT(g(hi), 0);
      for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it)
        (g(0.5 * (lo + hi)) > 0 ? hi : lo) = 0.5 * (lo + hi);
      auto held = [&](double s, signed char b, std::array<double, 2>& zd) {
        ContactState c = k.at(s);
        std::array<double, 2> z0{};
        const TangentialModel::Result own = law->evaluate(c, k.z(s), z0);
        for (int i = 0; i < 2; ++i)
          c.held[static_cast<std::size_t>(i)] = own.switching[static_cast<std::size_t>(i)] > 0 ? 1 : -1;
        c.held[static_cast<std::size_t>(j)] = b;
        return law->evaluate(c, k.z(s), zd);
      };
      std::array<double, 2> zp{}, zm{};
      const TangentialModel::Result p = held(hi, 1, zp), m = held(hi, -1, zm);
      const double tol = exact ? 1e-7 : 1e-9;  // the exact surface's root finders and table
      EXPECT_NEAR((p.force - m.force).norm() / p.force.norm(), 0, tol);
      EXPECT_NEAR((p.moment - m.moment).norm() / p.moment.norm(), 0, tol);
      EXPECT_NEAR((p.slip_rotation - m.slip_rotation).norm(), 0, tol * k.c.rotation_rate.norm());
      EXPECT_NEAR(zp[0] - zm[0], 0, tol * k.c.slip_velocity.norm());
      EXPECT_NEAR(zp[1] - zm[1], 0, tol * k.c.slip_velocity.norm());
      // How far outside its bound the carried wrench lies (0: on it).
      auto outside = [&](double s, const TangentialModel::Result& r) {
        const ContactState c = k.at(s);
        const double f = c.normal_force, a = c.patch_radius;
        if (j == 1) return (r.moment - c.normal.dot(r.moment) * c.normal).norm() / (f * a) - 1;
        const double F = r.force.norm() / (c.mu * f), M = std::abs(c.normal.dot(r.moment)) / (c.mu * f * a);
        return exact ? off_exact_surface(F, M, c.patch_exponent) : std::hypot(F, M / c.patch_c) - 1;
      };
      const double on = exact && j == 0 ? 2e-4 : 1e-9;  // the quadrature's error
      std::array<double, 2> zs{}, zf{}, zi{}, zu{};
      EXPECT_GT(outside(1.1 * hi, held(1.1 * hi, -1, zs)), 10 * on);
      EXPECT_NEAR(outside(1.1 * hi, held(1.1 * hi, 0, zf)), 0, on);  // unheld: brought back
      EXPECT_NEAR(outside(hi / 1.1, held(hi / 1.1, 1, zi)), 0, on);
      EXPECT_LT(outside(hi / 1.1, held(hi / 1.1, 0, zu)), -10 * on);
    }
  }
}

TEST(ElastoPlastic, PassesThePluginTestKit) {
  EXPECT_TRUE(testing::check_tangential_model(*model()));
  EXPECT_TRUE(testing::check_tangential_model(*model({{"rolling_arm", 0.2}, {"damping", 0}})));
  EXPECT_TRUE(testing::check_tangential_model(*model({}, "exact")));
}

// A bristle whose "damping" pushes along the slip: it creates energy, and
// the kit must say so, whether the model reports it (a negative dissipation)
// or hides it (claims none).
class PushingBristle final : public TangentialModel {
 public:
  explicit PushingBristle(bool honest) : honest_(honest) {}

 private:
  int do_state_size() const override { return 2; }
  Result do_evaluate(const ContactState& c, StateIn z, StateOut zd) const override {
    zd[0] = c.slip_velocity(0);
    zd[1] = c.slip_velocity(1);
    Result r;
    r.moment = c.strain_moment;  // carries the strain's elastic moment (no damper: nothing to book)
    r.force = 1000 * Eigen::Vector2d(z[0], z[1]) - 0.5 * c.slip_velocity;
    r.energy = 500 * (z[0] * z[0] + z[1] * z[1]);
    r.dissipation = honest_ ? -0.5 * c.slip_velocity.squaredNorm() : 0.0;
    return r;
  }
  bool honest_;
};

TEST(TangentialKit, RejectsAModelThatCreatesEnergy) {
  const ::testing::AssertionResult a = testing::check_tangential_model(PushingBristle(true));
  ASSERT_FALSE(a);
  EXPECT_NE(std::string(a.message()).find("passivity: "), std::string::npos)
      << a.message();
  const ::testing::AssertionResult b = testing::check_tangential_model(PushingBristle(false));
  ASSERT_FALSE(b);
  EXPECT_NE(std::string(b.message()).find("energy_balance: "), std::string::npos) << b.message();
}

TEST(Rolling, IsTheConstraint) {
  const auto r = test::registry().create_as<TangentialModel>(PluginKind::Tangential, "rolling", {});
  EXPECT_TRUE(r->constraint());
  EXPECT_EQ(r->state_size(), 0);
}

}  // namespace
}  // namespace torsim
