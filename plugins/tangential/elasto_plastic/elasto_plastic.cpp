#include "elasto_plastic.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "limit_surface.hpp"

namespace torsim::plugins {

ElastoPlastic::ElastoPlastic(const ParamSet& p)
    : k_(p.real("stiffness")),
      b_(p.real("damping")),
      tau_(p.real("min_relaxation")),
      rho_(p.real("rolling_arm")),
      preload_(p.choice("preload") == "rolling"),
      mindlin_(p.choice("stiffness_law") == "mindlin"),
      exact_(p.choice("limit_surface") == "exact") {
  if (exact_) {  // tabulated once per process, before any run needs them
    PatchLimitSurface::of(0.0);
    PatchLimitSurface::of(0.5);
  }
}

double ElastoPlastic::stiffness(const ContactState& c) const {
  return mindlin_ ? c.elastic.mindlin() : k_;
}

std::vector<ParamSpec> ElastoPlastic::params() {
  return {real_param("stiffness", "N/m", 2000, 1e-3, 1e12,
                     "tangential (shear) stiffness k_t of the fingertip's bristles"),
          real_param("damping", "N*s/m", 0.2, 0, 1e9,
                     "shear damping b_t of the bristles, in series with the slider (on the "
                     "bristles' rate)"),
          real_param("min_relaxation", "s", 1e-4, 1e-9, 1,
                     "dampers are raised to at least this times their element's stiffness "
                     "(a slider needs a damper in series)"),
          real_param("rolling_arm", "1", 1.0, 0, 1e12,
                     "the in-plane moment's bound over f a: how far the centre of pressure may "
                     "move, over the patch radius (1: to the patch's edge; more lifts the bound)"),
          choice_param("preload", "rolling", {"rolling", "none"},
                       "initial bristle deflection: the rolling force at t = 0 / k_t, or zero"),
          choice_param("stiffness_law", "given", {"given", "mindlin"},
                       "k_t: the stiffness parameter, or Mindlin's 8 G a / (2 - nu) from the "
                       "normal law's stiffness at t = 0 (contact.friction.poisson)"),
          choice_param("limit_surface", "ellipse", {"ellipse", "exact"},
                       "the friction pair's limit surface: the ellipse of c, or the exact "
                       "integrals of Coulomb friction over the patch for its pressure")};
}

void ElastoPlastic::do_initial_state(const ContactState& c, StateOut z) const {
  const double k = stiffness(c);
  z[0] = preload_ ? c.initial_force(0) / k : 0.0;
  z[1] = preload_ ? c.initial_force(1) / k : 0.0;
}

void ElastoPlastic::do_state_edges(const ContactState& c, StateOut edge) const {
  edge[0] = edge[1] = c.mu * std::max(c.normal_force, 0.0) / stiffness(c);
}

namespace {

/// φ(λ) = Σ_j a_j / (1 + b_j λ)² − 1 and φ'(λ), the sliding equation.
struct Phi {
  double value, slope;
};
inline Phi slide_equation(const double (&a)[3], const double (&b)[3], double lambda) {
  Phi p{-1, 0};
  for (int j = 0; j < 3; ++j) {
    const double q = 1 / (1 + b[j] * lambda);
    p.value += a[j] * q * q;
    p.slope -= 2 * a[j] * b[j] * q * q * q;
  }
  return p;
}

/// The root λ ≥ 0 of Σ_j a_j / (1 + b_j λ)² = 1 where Σ a_j > 1 (a_j ≥ 0,
/// b_j > 0 where a_j > 0): the left side decreases and is convex in λ, so
/// Newton's method from a point below the root rises to it monotonically.
double slide_rate(const double (&a)[3], const double (&b)[3]) {
  double sum = 0, b_max = 0;
  for (int j = 0; j < 3; ++j) {
    sum += a[j];
    if (a[j] > 0) b_max = std::max(b_max, b[j]);
  }
  double lambda = (std::sqrt(sum) - 1) / b_max;  // the root with every b_j at b_max: below it
  for (int it = 0; it < 100; ++it) {
    const Phi phi = slide_equation(a, b, lambda);
    const double step = -phi.value / phi.slope;
    lambda += step;
    if (!(step > 1e-15 * lambda)) break;  // converged (or the rounding of φ's sign)
  }
  return lambda;
}

/// The same root where Σ a_j < 1 (a sliding branch held inside its surface):
/// λ ∈ (−1/b_max, 0), where the left side falls from +∞ to Σ a_j − 1 < 0.
/// Newton's method kept inside the bracket (bisection when it leaves it).
double slide_rate_inside(const double (&a)[3], const double (&b)[3]) {
  double b_max = 0;
  for (int j = 0; j < 3; ++j)
    if (a[j] > 0) b_max = std::max(b_max, b[j]);
  double lo = -1 / b_max, hi = 0, lambda = 0;
  for (int it = 0; it < 200; ++it) {
    const Phi phi = slide_equation(a, b, lambda);
    if (phi.value == 0) return lambda;
    (phi.value > 0 ? lo : hi) = lambda;
    double next = lambda - phi.value / phi.slope;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - lambda) <= 1e-15 * std::abs(lambda) || hi - lo <= 1e-15 * std::abs(lo))
      return next;
    lambda = next;
  }
  return lambda;
}

}  // namespace

TangentialModel::Result ElastoPlastic::do_evaluate(const ContactState& c, StateIn z,
                                                   StateOut zdot) const {
  const double k = stiffness(c);
  const double bt = std::max(b_, tau_ * k);
  // (a strain of no stiffness still has a damper: its moment is relieved at a finite rate)
  const double bp = std::max({c.strain_damping, tau_ * c.strain_stiffness, tau_ * 1e-12});
  const double bq = std::max({c.tilt_damping, tau_ * c.tilt_stiffness, tau_ * 1e-12});
  // Limits. Where one vanishes (no normal force, no patch: contact is being
  // lost) its component carries nothing: W_j = 0, all its trial relieved.
  const double f = std::max(c.normal_force, 0.0);
  const double limit[3] = {c.mu * f, c.mu * f, c.patch_c * c.mu * f * c.patch_radius};
  const double R = rho_ * f * c.patch_radius;
  const Vec3& n = c.normal;
  const Eigen::Vector2d& v = c.slip_velocity;

  // The friction slider: (F_Y, F_Z, W_n). The trial wrench sticks (no slip).
  const double En[3] = {k * z[0], k * z[1], n.dot(c.strain_moment)};
  const double u[3] = {v(0), v(1), c.spin};
  const double B[3] = {bt, bt, bp};
  double W[3], slip[3] = {0, 0, 0}, N[3], trial2 = 0;
  bool free_[3];
  for (int j = 0; j < 3; ++j) {
    W[j] = En[j] + B[j] * u[j];
    free_[j] = !(limit[j] > 0);
    N[j] = free_[j] ? 0.0 : 1 / limit[j];
    trial2 += (N[j] * W[j]) * (N[j] * W[j]);
  }
  Result out;
  for (int j = 0; j < 3; ++j)
    if (free_[j] && W[j] != 0) {  // a vanished limit: the component slips its whole trial
      slip[j] = W[j] / B[j];
      W[j] = 0;
      out.sliding = true;
    }
  // The patch's own surface (limit_surface.hpp), where both limits stand;
  // else the ellipse.
  const bool exact_surface = exact_ && !free_[0] && !free_[2];
  if (exact_surface) {
    const PatchLimitSurface& S = PatchLimitSurface::of(c.patch_exponent);
    if (std::abs(S.c() - c.patch_c) > 1e-9)
      throw std::invalid_argument("the contact's patch_c " + std::to_string(c.patch_c) +
                                  " is not that of its pressure exponent " +
                                  std::to_string(c.patch_exponent));
    const double F_star = std::hypot(W[0], W[1]), M_star = std::abs(W[2]);
    const double mf = limit[0], mfa = limit[0] * c.patch_radius;  // the units μ f, μ f a
    const double fn = F_star / mf, mn = M_star / mfa, beta = c.patch_radius * c.patch_radius * bt / bp;
    // held sticking: the trial kept; held slipping: returned from inside too
    const PatchLimitSurface::Return ret = S.project(fn, mn, beta, c.held[0]);
    out.switching[0] = ret.switching;
    if (ret.outside) {
      const double F = ret.F * mf, M = ret.M * mfa;
      const double scale = F_star > 0 ? F / F_star : 0.0;
      for (int j = 0; j < 2; ++j) {
        const double carried = W[j] * scale;
        slip[j] = (W[j] - carried) / B[j];
        W[j] = carried;
      }
      const double carried = std::copysign(M, W[2]);
      slip[2] = (W[2] - carried) / B[2];
      W[2] = carried;
      out.sliding = true;
    }
  }
  // The friction slider's branch on the ellipse: held (ContactState::held),
  // else its state's.
  const int held_f = c.held[0];
  const bool slides = held_f != 0 ? held_f > 0 && trial2 > 0 : trial2 > 1;
  if (!exact_surface) out.switching[0] = std::sqrt(trial2) - 1;
  if (!exact_surface && slides) {
    // slides: W_j = W*_j / (1 + B_j N_j² λ), slip_j = λ N_j² W_j
    double a[3], b[3];
    for (int j = 0; j < 3; ++j) {
      a[j] = (N[j] * W[j]) * (N[j] * W[j]);
      b[j] = B[j] * N[j] * N[j];
    }
    const double lambda = trial2 > 1 ? slide_rate(a, b) : slide_rate_inside(a, b);
    for (int j = 0; j < 3; ++j) {
      if (free_[j]) continue;
      W[j] /= 1 + b[j] * lambda;
      slip[j] = lambda * N[j] * N[j] * W[j];
    }
    out.sliding = true;
  }
  // The rolling slider: the in-plane moment, brought back radially to R.
  const Vec3 Et = c.strain_moment - n.dot(c.strain_moment) * n;
  const Vec3 wt = c.rotation_rate - c.spin * n;
  // (a strain of the spin alone, of no tilt moment, stiffness or damping, carries no tilt)
  const bool tilts = c.tilt_stiffness > 0 || c.tilt_damping > 0 || Et.squaredNorm() > 0;
  const double bw = tilts ? bq : 0.0;
  Vec3 Wt = Et + bw * wt, sigma_t = Vec3::Zero();
  const double wt_norm = Wt.norm();
  const int held_t = c.held[1];
  out.switching[1] = R > 0 ? wt_norm / R - 1 : (wt_norm > 0 ? 1.0 : -1.0);
  if (held_t != 0 ? held_t > 0 && wt_norm > 0 : wt_norm > R) {
    const Vec3 back = R > 0 ? Vec3((R / wt_norm) * Wt) : Vec3::Zero();
    sigma_t = (Wt - back) / bq;
    Wt = back;
    out.tilting = true;
  }
  zdot[0] = v(0) - slip[0];
  zdot[1] = v(1) - slip[1];
  out.force = Eigen::Vector2d(W[0], W[1]);
  out.moment = W[2] * n + Wt;
  out.slip_rotation = slip[2] * n + sigma_t;
  out.energy = 0.5 * k * (z[0] * z[0] + z[1] * z[1]);
  out.slide_speed = std::hypot(slip[0], slip[1]);
  out.damper_force = Eigen::Vector2d(bt * zdot[0], bt * zdot[1]);
  const double spin_rate = c.spin - slip[2];           // the strain's rates, after the slips
  const Vec3 tilt_rate = wt - sigma_t;
  out.damper_moment = bp * spin_rate * n + bw * tilt_rate;
  out.dissipation = W[0] * slip[0] + W[1] * slip[1] + W[2] * slip[2] + Wt.dot(sigma_t) +
                    bt * (zdot[0] * zdot[0] + zdot[1] * zdot[1]) + bp * spin_rate * spin_rate +
                    bw * tilt_rate.squaredNorm();
  return out;
}

}  // namespace torsim::plugins
