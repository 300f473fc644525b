// The test kit for model authors (GoogleTest): one call runs every check
// that applies to a normal model, a torsion model, a tangential (friction)
// model or a controller, over a few thousand states, and reports every
// violation with its check, output, expected and actual value, tolerance and
// state.
//
//   #include <torsim/testing/model_checks.hpp>
//   TEST(MyModel, PassesTheTorsimChecks) {
//     MyModel m(torsim::default_params(MyModel::params()));
//     EXPECT_TRUE(torsim::testing::check_torsion_model(m));
//   }
//   // one check alone, at another seed:
//   EXPECT_TRUE(check_torsion_model(m, {.seed = 7, .only = {"passivity"}}));
//
// The states (contact models), all reproducible from KitOptions::seed:
//   trajectory   the paper scenario's contacts every 20 ms (contact_motion.hpp),
//                with the model's own states integrated along them from its
//                initial state (what the model reaches in the paper scenario);
//   perturbed    those contacts with the normal force ×0.1 and ×3, the
//                velocities ×−1 and ×10, the penetration ×0.01 and ×2.5, the
//                contact separating and pressing at 5 cm/s, the states ×2
//                and ×−1, and the relative spin at ±max_spin;
//   edges        each state at ±0.5, ±1, ±1.5 and ±2 times its edge (what the
//                model declares in state_edges(), else the largest value the
//                trajectory reached), at the recorded spin and at ±max_spin:
//                an edge depends on the contact (the normal force), which can
//                drop faster than the state relaxes, so states past it are
//                reachable;
//   random       random_states draws of contact, velocities and states
//                around those.
//
// The checks (each by name; KitOptions::only runs some alone):
//   finite_outputs    every output finite, by name (object_torque[2], ...);
//   state_derivative  every state derivative written and finite;
//   passivity         dissipation ≥ 0                   (claims().passive);
//   energy_balance    dE/dt = P_in − D by a central difference of E along
//                     the motion                         (claims().conservative)
//                       normal:     P_in = f Δṙ
//                       torsion:    P_in = −(τ_obj·ω + τ_fingerᵀ q̇ − f_n Δṙ)
//                       tangential: P_in = F_t·v_slip + M_s σ
//                       controller: dV/dt = −u·q̇ − D
//   static_force      (normal, stateless) ∂E/∂Δr = f at Δṙ = 0;
//   slip_relief       (torsion, SlipCoupling::Strain) a patch slip δφ changes
//                     E by −M_s δφ and M_s by −k_φ δφ, and k_φ ≥ 0;
//   trajectory_replay the model's states stay finite along the trajectory;
//   held_branches     (tangential, switches() > 0) every switching function
//                     finite, and each law held on the branch its switching
//                     function gives: every output and state derivative
//                     exactly the unheld evaluation's.
// Claims (torsim/claims.hpp) are the model's: a model that does not claim
// passivity or energy consistency skips that check (the report lists what
// was skipped and why), unless the check is named in KitOptions::only.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "torsim/controller.hpp"
#include "torsim/hand.hpp"
#include "torsim/kinematics.hpp"
#include "torsim/normal_model.hpp"
#include "torsim/tangential_model.hpp"
#include "torsim/plugin_object.hpp"
#include "torsim/testing/contact_motion.hpp"
#include "torsim/testing/integrator_checks.hpp"
#include "torsim/testing/kit.hpp"
#include "torsim/testing/shape_checks.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim::testing {

/// The options' former name.
using CheckOptions = KitOptions;

namespace detail {

inline std::vector<double> advanced(const std::vector<double>& z, const std::vector<double>& zd,
                                    double h) {
  std::vector<double> r(z);
  for (std::size_t i = 0; i < r.size(); ++i) r[i] += h * zd[i];
  return r;
}

inline std::string describe_state(const std::vector<double>& z) {
  std::ostringstream s;
  s.precision(6);
  s << "z = (";
  for (std::size_t i = 0; i < z.size(); ++i) s << (i ? ", " : "") << z[i];
  s << ")";
  return s.str();
}

/// A contact and model state the kit evaluates the model at.
struct Probe {
  ContactMotion motion;
  std::vector<double> z;
  std::string source;  ///< e.g. "paper t = 3.02 s, finger 1, normal force x0.1"
  std::string where() const {
    std::ostringstream s;
    s.precision(6);
    s << source << "; dr = " << motion.dr << " m, dr_rate = " << motion.dr_rate
      << " m/s, f = " << motion.force << " N, spin = " << motion.spin() << " rad/s";
    if (!z.empty()) s << ", " << describe_state(z);
    return s.str();
  }
};

/// The motion with its relative spin r_Xᵀ(ω − J_ω q̇) set to s (the object's ω changed).
inline ContactMotion with_spin(ContactMotion m, double s) {
  const ContactState c = m.at(0);
  m.omega += (s - c.normal.dot(c.omega_object - c.omega_tip)) * c.normal;
  return m;
}

/// The model's states along the paper trajectory, per record (empty for a
/// stateless model), integrated from its initial state by RK4 with
/// step-doubling error control through the interpolated contacts.
struct Replay {
  std::vector<std::vector<double>> z;  ///< per record
  std::vector<double> largest;         ///< max |z_j| over the records
  std::vector<std::string> failures;   ///< per finger, empty when it went through
};

template <class Model>
Replay replay(const Model& m, const std::vector<ContactRecord>& recs) {
  const std::size_t n = static_cast<std::size_t>(m.state_size());
  Replay out;
  out.z.assign(recs.size(), std::vector<double>(n, 0.0));
  out.largest.assign(n, 0.0);
  if (n == 0) return out;
  std::vector<double> zd(n), k1(n), k2(n), k3(n), k4(n), tmp(n);
  for (int finger = 0; finger < 2; ++finger) {
    std::vector<std::size_t> idx;
    for (std::size_t k = 0; k < recs.size(); ++k)
      if (recs[k].motion.finger == finger) idx.push_back(k);
    if (idx.empty()) continue;
    std::vector<double> z(n, 0.0);
    m.initial_state(recs[idx[0]].motion.at(0), z);
    out.z[idx[0]] = z;
    double h = 1e-4;
    long steps = 0;
    std::string failure;
    for (std::size_t s = 0; s + 1 < idx.size() && failure.empty(); ++s) {
      const ContactRecord &a = recs[idx[s]], &b = recs[idx[s + 1]];
      auto f = [&](double t, const std::vector<double>& y, std::vector<double>& dy) {
        const double u = (t - a.t) / (b.t - a.t);
        m.evaluate(interpolate(a.motion, b.motion, std::clamp(u, 0.0, 1.0)).at(0), y, dy);
      };
      auto rk4 = [&](double t, const std::vector<double>& y, double hh, std::vector<double>& yo) {
        f(t, y, k1);
        for (std::size_t j = 0; j < n; ++j) tmp[j] = y[j] + 0.5 * hh * k1[j];
        f(t + 0.5 * hh, tmp, k2);
        for (std::size_t j = 0; j < n; ++j) tmp[j] = y[j] + 0.5 * hh * k2[j];
        f(t + 0.5 * hh, tmp, k3);
        for (std::size_t j = 0; j < n; ++j) tmp[j] = y[j] + hh * k3[j];
        f(t + hh, tmp, k4);
        for (std::size_t j = 0; j < n; ++j)
          yo[j] = y[j] + hh / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
      };
      double t = a.t;
      std::vector<double> full(n), half(n), half2(n);
      while (t < b.t && failure.empty()) {
        h = std::min(h, b.t - t);
        rk4(t, z, h, full);
        rk4(t, z, 0.5 * h, half);
        rk4(t + 0.5 * h, half, 0.5 * h, half2);
        double err = 0;
        for (std::size_t j = 0; j < n; ++j)
          err = std::max(err, std::abs(full[j] - half2[j]) / (1e-10 + 1e-7 * std::abs(half2[j])));
        if (!std::isfinite(err)) {
          if (h < 1e-10) {
            std::ostringstream e;
            e << "the states became non-finite at t = " << t << " s";
            failure = e.str();
          }
          h *= 0.25;
          continue;
        }
        if (err <= 1 || h < 1e-10) {
          t += h;
          z = half2;
          if (++steps > 2000000) failure = "more than 2e6 steps";
        }
        h *= std::clamp(0.9 * std::pow(std::max(err, 1e-10), -0.2), 0.2, 4.0);
      }
      out.z[idx[s + 1]] = z;
      for (std::size_t j = 0; j < n; ++j)
        out.largest[j] = std::max(out.largest[j], std::abs(z[j]));
    }
    if (!failure.empty()) out.failures.push_back("finger " + std::to_string(finger) + ": " + failure);
  }
  return out;
}

/// The probes of a contact model (see the file comment). `edge_of(c, e)`
/// fills the declared edges at contact c (NaN: none).
template <class Model>
std::vector<Probe> contact_probes(const Model& m, const KitOptions& o, const Replay& rp,
                                  double fallback_scale) {
  const std::vector<ContactRecord>& recs = paper_trajectory();
  const std::size_t n = static_cast<std::size_t>(m.state_size());
  const int stride = std::max(1, o.trajectory_stride);
  std::vector<Probe> probes;
  auto source = [&](std::size_t k, const char* what) {
    std::ostringstream s;
    s << "paper t = " << recs[k].t << " s, finger " << recs[k].motion.finger + 1 << what;
    return s.str();
  };
  auto scale_of = [&](const ContactState& c, std::vector<double>& e) {
    e.assign(n, std::numeric_limits<double>::quiet_NaN());
    m.state_edges(c, e);
    for (std::size_t j = 0; j < n; ++j)
      if (!(std::isfinite(e[j]) && e[j] > 0))
        e[j] = rp.largest[j] > 0 ? rp.largest[j] : fallback_scale;
  };
  std::vector<double> edge;
  for (std::size_t k = 0; k < recs.size(); k += static_cast<std::size_t>(stride)) {
    const ContactMotion& mo = recs[k].motion;
    const std::vector<double>& z = rp.z[k];
    probes.push_back({mo, z, source(k, "")});
    if (k % static_cast<std::size_t>(5 * stride) == 0) {
      auto add = [&](ContactMotion p, std::vector<double> zz, const char* what) {
        probes.push_back({p, std::move(zz), source(k, what)});
      };
      ContactMotion p = mo;
      p.force *= 0.1;
      add(p, z, ", normal force x0.1");
      p = mo;
      p.force *= 3;
      add(p, z, ", normal force x3");
      for (double s : {-1.0, 10.0}) {
        p = mo;
        p.omega *= s;
        p.qdot *= s;
        p.dr_rate *= s;
        p.force_rate *= s;
        add(p, z, s < 0 ? ", velocities x-1" : ", velocities x10");
      }
      p = mo;
      p.dr *= 0.01;
      add(p, z, ", penetration x0.01");
      p = mo;
      p.dr *= 2.5;
      add(p, z, ", penetration x2.5");
      p = mo;
      p.dr_rate = -0.05;
      add(p, z, ", separating at 5 cm/s");
      p = mo;
      p.dr_rate = 0.05;
      add(p, z, ", pressing at 5 cm/s");
      if (n > 0) {
        std::vector<double> z2(z), zm(z);
        for (std::size_t j = 0; j < n; ++j) {
          z2[j] *= 2;
          zm[j] *= -1;
        }
        add(mo, z2, ", states x2");
        add(mo, zm, ", states x-1");
      }
      add(with_spin(mo, o.max_spin), z, ", spin +max_spin");
      add(with_spin(mo, -o.max_spin), z, ", spin -max_spin");
    }
    if (n > 0 && k % static_cast<std::size_t>(10 * stride) == 0) {
      scale_of(mo.at(0), edge);
      for (std::size_t j = 0; j < n; ++j)
        for (double f : {-2.0, -1.5, -1.0, -0.5, 0.5, 1.0, 1.5, 2.0})
          for (double spin : {std::numeric_limits<double>::quiet_NaN(), o.max_spin, -o.max_spin}) {
            std::vector<double> ze(z);
            ze[j] = f * edge[j];
            std::ostringstream s;
            s << ", state " << j << " at " << f << " x its edge " << edge[j];
            if (std::isfinite(spin)) s << ", spin " << spin << " rad/s";
            probes.push_back({std::isfinite(spin) ? with_spin(mo, spin) : mo, ze,
                              source(k, s.str().c_str())});
          }
    }
  }
  std::mt19937 g(o.seed);
  std::uniform_real_distribution<double> u(-1, 1), p01(0, 1);
  for (int r = 0; r < o.random_states; ++r) {
    const std::size_t k = g() % recs.size();
    ContactMotion mo = recs[k].motion;
    const double v = 10 * u(g);
    mo.omega *= v;
    mo.qdot *= v;
    mo.force_rate *= v;
    mo.force *= std::pow(10.0, -2 + 2.7 * p01(g));
    mo.dr = std::pow(10.0, -5 + 2.9 * p01(g));  // 1e-5 .. 8e-3 m
    mo.dr0 = std::pow(10.0, -5 + 2.9 * p01(g));
    mo.dr_rate = (g() % 3 == 0) ? 0.0 : 0.05 * u(g);
    mo.q += 0.3 * Vec3(u(g), u(g), u(g));
    if (g() % 2) mo = with_spin(mo, o.max_spin * u(g));
    std::vector<double> z(rp.z[k]);
    scale_of(mo.at(0), edge);
    for (std::size_t j = 0; j < n; ++j) z[j] = 2 * edge[j] * u(g);
    std::ostringstream s;
    s << "random state " << r << " (seed " << o.seed << ") near paper t = " << recs[k].t << " s";
    probes.push_back({mo, z, s.str()});
  }
  return probes;
}

/// A central difference and the rounding error it carries: E(±h) each
/// rounded to a few ulps, so |error| ≤ 8 ε (|E+| + |E−|) / 2h.
struct Rate {
  double value = 0, roundoff = 0;
};
inline Rate central(double ep, double em, double h) {
  return {(ep - em) / (2 * h),
          8 * std::numeric_limits<double>::epsilon() * (std::abs(ep) + std::abs(em)) / (2 * h)};
}

/// dE/dt along the motion by a central difference, the step small enough that
/// Δr moves by at most 1e-4 of itself.
template <class Model>
Rate energy_rate(const Model& m, const ContactMotion& mo, const std::vector<double>& z,
                 const std::vector<double>& zd, std::vector<double>& scratch, double fd_step) {
  const double h =
      std::min(fd_step, 1e-4 * mo.dr / std::max(std::abs(mo.dr_rate), 1e-300));
  const double ep = m.evaluate(mo.at(h), advanced(z, zd, h), scratch).energy;
  const double em = m.evaluate(mo.at(-h), advanced(z, zd, -h), scratch).energy;
  return central(ep, em, h);
}

/// Records the trajectory replay's outcome (check trajectory_replay).
inline void report_replay(Report& rep, const Replay& rp) {
  if (!rep.wants("trajectory_replay")) return;
  for (int finger = 0; finger < 2; ++finger) {
    std::string why;
    for (const std::string& f : rp.failures)
      if (f.rfind("finger " + std::to_string(finger), 0) == 0) why = f;
    rep.holds("trajectory_replay", "states", why.empty(), 1, 0,
              [&] { return "the paper trajectory, " + why; });
  }
}

/// The state derivative is written (prefilled NaN) and finite.
inline bool report_derivative(Report& rep, const std::vector<double>& zd, const Probe& p) {
  bool ok = true;
  if (!rep.wants("state_derivative")) return ok;
  for (std::size_t j = 0; j < zd.size(); ++j)
    ok &= rep.finite("state_derivative", "zdot[" + std::to_string(j) + "]", zd[j],
                     [&] { return p.where(); });
  return ok;
}

/// The energy checks a model's claims ask for (torsim/claims.hpp).
struct Claimed {
  bool passive, conservative;
};
template <class Model>
Claimed claimed_checks(Report& rep, const Model& m) {
  const ModelClaims c = m.claims();
  return {rep.wants("passivity", c.passive, "not claimed"),
          rep.wants("energy_balance", c.conservative, "not claimed")};
}

inline std::string indexed(const char* name, int i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

}  // namespace detail

/// Runs the checks on a normal model (see the file comment).
inline ::testing::AssertionResult check_normal_model(const NormalModel& m,
                                                     const KitOptions& o = {}) {
  Report rep("normal model", o);
  const auto [passive, conservative] = detail::claimed_checks(rep, m);
  const bool stat = rep.wants("static_force", m.state_size() == 0, "the model has states");
  const bool fin = rep.wants("finite_outputs");
  const detail::Replay rp = detail::replay(m, paper_trajectory());
  detail::report_replay(rep, rp);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const detail::Probe& p : detail::contact_probes(m, o, rp, o.state_scale)) {
    std::vector<double> zd(p.z.size(), nan), scratch(p.z.size(), nan);
    const NormalModel::Result r = m.evaluate(p.motion.at(0), p.z, zd);
    auto where = [&] { return p.where(); };
    if (fin) {
      bool ok = rep.finite("finite_outputs", "force", r.force, where);
      ok &= rep.finite("finite_outputs", "energy", r.energy, where);
      ok &= rep.finite("finite_outputs", "dissipation", r.dissipation, where);
      if (!ok) continue;
    }
    if (!detail::report_derivative(rep, zd, p)) continue;
    const double rate = p.motion.dr_rate;
    const double scale = std::abs(r.force * rate) + std::abs(r.dissipation) + 1e-12;
    if (passive) rep.at_least("passivity", "dissipation", 0.0, r.dissipation, 1e-12 * scale, where);
    if (conservative) {
      const detail::Rate dEdt = detail::energy_rate(m, p.motion, p.z, zd, scratch, o.fd_step);
      rep.near("energy_balance", "dE/dt", r.force * rate - r.dissipation, dEdt.value,
               o.tolerance * scale + dEdt.roundoff + 1e-14, where);
    }
    if (stat) {
      ContactMotion a = p.motion, b = p.motion, c0 = p.motion;
      a.dr_rate = b.dr_rate = c0.dr_rate = 0;
      const double hd = 1e-6 * std::max(p.motion.dr, 1e-6);
      a.dr += hd;
      b.dr -= hd;
      const double f0 = m.evaluate(c0.at(0), {}, {}).force;
      const double dE =
          (m.evaluate(a.at(0), {}, {}).energy - m.evaluate(b.at(0), {}, {}).energy) / (2 * hd);
      rep.near("static_force", "dE/d(dr) at dr_rate = 0", f0, dE,
               o.tolerance * std::max(std::abs(f0), 1e-9), where);
    }
  }
  return rep.result();
}

/// Runs the checks on a torsion model (see the file comment).
inline ::testing::AssertionResult check_torsion_model(const TorsionModel& m,
                                                      const KitOptions& o = {}) {
  Report rep("torsion model", o);
  const auto [passive, conservative] = detail::claimed_checks(rep, m);
  bool slip = rep.wants("slip_relief", m.slip_coupling() == TorsionModel::SlipCoupling::Strain,
                        "no strain a slipping patch relieves");
  const bool fin = rep.wants("finite_outputs");
  if (slip && m.slip_coupling() != TorsionModel::SlipCoupling::Strain) {
    rep.holds("slip_relief", "slip_coupling", false, 1, 0,
              [] { return std::string("the model does not declare a strain a patch relieves"); });
    slip = false;
  }
  const detail::Replay rp = detail::replay(m, paper_trajectory());
  detail::report_replay(rep, rp);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = static_cast<std::size_t>(m.state_size());
  for (const detail::Probe& p : detail::contact_probes(m, o, rp, o.state_scale)) {
    std::vector<double> zd(n, nan), scratch(n, nan);
    const ContactState c = p.motion.at(0);
    const TorsionModel::Result r = m.evaluate(c, p.z, zd);
    auto where = [&] { return p.where(); };
    if (fin) {
      bool ok = true;
      for (int i = 0; i < 3; ++i) {
        ok &= rep.finite("finite_outputs", detail::indexed("object_torque", i), r.object_torque[i],
                         where);
        ok &= rep.finite("finite_outputs", detail::indexed("finger_torque", i), r.finger_torque[i],
                         where);
      }
      ok &= rep.finite("finite_outputs", "normal_force", r.normal_force, where);
      ok &= rep.finite("finite_outputs", "energy", r.energy, where);
      ok &= rep.finite("finite_outputs", "dissipation", r.dissipation, where);
      if (!ok) continue;
    }
    if (!detail::report_derivative(rep, zd, p)) continue;
    const double rate = p.motion.dr_rate;
    const double power = r.object_torque.dot(c.omega_object) + r.finger_torque.dot(c.qdot) -
                         r.normal_force * rate;
    const double scale = std::abs(r.object_torque.dot(c.omega_object)) +
                         std::abs(r.finger_torque.dot(c.qdot)) + std::abs(r.normal_force * rate) +
                         std::abs(r.dissipation) + 1e-15;
    if (passive) rep.at_least("passivity", "dissipation", 0.0, r.dissipation, 1e-12 * scale, where);
    if (conservative) {
      const detail::Rate dEdt = detail::energy_rate(m, p.motion, p.z, zd, scratch, o.fd_step);
      rep.near("energy_balance", "dE/dt", -power - r.dissipation, dEdt.value,
               o.tolerance * scale + dEdt.roundoff + 1e-14, where);
    }
    if (slip) {
      // No relative rotation: only the relief moves the state. A slip about
      // the normal (every strain has that component) and one in a random
      // direction: the strain's energy falls by M_e·σ, its normal moment at
      // its stiffness.
      ContactState cs = c;
      cs.omega_object = cs.omega_tip;
      const double h = 1e-6;
      const TorsionModel::PatchStrain ps = m.patch_strain(cs, p.z);
      for (const Vec3& sigma : {Vec3(cs.normal), Vec3(Vec3(0.3, -0.8, 0.52).normalized())}) {
        std::vector<double> dz(n, 0.0);
        m.relieve(cs, p.z, sigma, dz);
        const detail::Rate dE =
            detail::central(m.evaluate(cs, detail::advanced(p.z, dz, h), scratch).energy,
                            m.evaluate(cs, detail::advanced(p.z, dz, -h), scratch).energy, h);
        const double tol = o.tolerance * (ps.moment.norm() + std::abs(ps.stiffness) + 1e-12);
        rep.near("slip_relief", "dE/dt (expected -M_e . sigma)", -ps.moment.dot(sigma), dE.value,
                 tol + dE.roundoff, where);
        if (sigma == cs.normal) {
          const double dM = (cs.normal.dot(m.patch_strain(cs, detail::advanced(p.z, dz, h)).moment) -
                             cs.normal.dot(m.patch_strain(cs, detail::advanced(p.z, dz, -h)).moment)) /
                            (2 * h);
          rep.near("slip_relief", "d(M_e . r_X)/dphi (expected -k_phi)", -ps.stiffness, dM, tol,
                   where);
        }
      }
      rep.at_least("slip_relief", "k_phi", 0.0, ps.stiffness, 0.0, where);
      rep.at_least("slip_relief", "b_phi", 0.0, ps.damping, 0.0, where);
    }
  }
  return rep.result();
}

/// Only the slip_relief check (a model whose strain a slipping patch relieves).
inline ::testing::AssertionResult check_torsion_slip(const TorsionModel& m, KitOptions o = {}) {
  o.only = {"slip_relief"};
  return check_torsion_model(m, o);
}

/// Runs the checks on a controller on the hand of `hand` (joint data only),
/// at the setpoint sp: finite_outputs, passivity, energy_balance.
inline ::testing::AssertionResult check_controller(const Controller& ctl, const HandParams& hand,
                                                   const Setpoint& sp, const KitOptions& o = {}) {
  Report rep("controller", o);
  const auto [passive, conservative] = detail::claimed_checks(rep, ctl);
  const bool fin = rep.wants("finite_outputs");
  const FingerInertia in = FingerInertia::from(hand);
  auto sense = [&](const std::array<Vec3, 2>& q, const std::array<Vec3, 2>& qd) {
    std::array<FingerSense, 2> s;
    for (int i = 0; i < 2; ++i) {
      FingerKinematics k;
      finger_kinematics(hand, in, hand.base[i], q[i], qd[i], k);
      s[i] = FingerSense{q[i], qd[i], k.tip, k.tip_velocity, k.J0, k.Jw};
    }
    return s;
  };
  struct Joints {
    std::array<Vec3, 2> q, qd;
    std::string where;
  };
  std::vector<Joints> states;
  const std::vector<ContactRecord>& recs = paper_trajectory();
  for (std::size_t k = 0; k + 1 < recs.size(); k += 2 * std::max(1, o.trajectory_stride)) {
    const ContactMotion &a = recs[k].motion, &b = recs[k + 1].motion;
    std::ostringstream s;
    s << "paper t = " << recs[k].t << " s";
    states.push_back({{a.q, b.q}, {a.qdot, b.qdot}, s.str()});
    states.push_back({{a.q, b.q}, {-10 * a.qdot, -10 * b.qdot}, s.str() + ", velocities x-10"});
  }
  std::mt19937 g(o.seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < o.random_states; ++k) {
    const std::size_t r = 2 * (g() % (recs.size() / 2));
    const ContactMotion &a = recs[r].motion, &b = recs[r + 1].motion;
    std::ostringstream s;
    s << "random state " << k << " (seed " << o.seed << ") near paper t = " << recs[r].t << " s";
    states.push_back({{a.q + 0.3 * Vec3(u(g), u(g), u(g)), b.q + 0.3 * Vec3(u(g), u(g), u(g))},
                      {3 * Vec3(u(g), u(g), u(g)), 3 * Vec3(u(g), u(g), u(g))},
                      s.str()});
  }
  for (const Joints& st : states) {
    const Controller::Result r = ctl.evaluate(sense(st.q, st.qd), sp, nullptr);
    auto where = [&] {
      std::ostringstream s;
      s.precision(6);
      s << st.where << "; q = (" << st.q[0].transpose() << "; " << st.q[1].transpose()
        << "), qdot = (" << st.qd[0].transpose() << "; " << st.qd[1].transpose() << ")";
      return s.str();
    };
    if (fin) {
      bool ok = true;
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 3; ++j)
          ok &= rep.finite("finite_outputs", "u[" + std::to_string(i) + "][" + std::to_string(j) + "]",
                           r.u[i][j], where);
      ok &= rep.finite("finite_outputs", "potential", r.potential, where);
      ok &= rep.finite("finite_outputs", "dissipation", r.dissipation, where);
      if (!ok) continue;
    }
    const double power = r.u[0].dot(st.qd[0]) + r.u[1].dot(st.qd[1]);
    if (passive)
      rep.at_least("passivity", "dissipation", 0.0, r.dissipation,
                   1e-12 * (std::abs(power) + 1e-15), where);
    if (conservative) {
      const double h = o.fd_step;
      std::array<Vec3, 2> qp = st.q, qm = st.q;
      for (int i = 0; i < 2; ++i) {
        qp[i] += h * st.qd[i];
        qm[i] -= h * st.qd[i];
      }
      const detail::Rate dVdt = detail::central(ctl.evaluate(sense(qp, st.qd), sp).potential,
                                                ctl.evaluate(sense(qm, st.qd), sp).potential, h);
      const double scale =
          std::abs(power) + std::abs(r.dissipation) + std::abs(dVdt.value) + 1e-15;
      rep.near("energy_balance", "dV/dt", -power - r.dissipation, dVdt.value,
               o.tolerance * scale + dVdt.roundoff, where);
    }
  }
  return rep.result();
}

/// Runs the checks on a compliant tangential model (nothing for `rolling`),
/// over the paper's contacts with sliding velocities, spins, friction
/// coefficients, strain moments inside and outside the limit surface and
/// states up to twice their edges: finite_outputs, state_derivative,
/// passivity, energy_balance, held_branches.
inline ::testing::AssertionResult check_tangential_model(const TangentialModel& m,
                                                         const KitOptions& o = {}) {
  Report rep("tangential model", o);
  if (m.constraint()) {
    rep.wants("finite_outputs", false, "the rolling constraint evaluates nothing");
    return rep.result();
  }
  const auto [passive, conservative] = detail::claimed_checks(rep, m);
  const bool fin = rep.wants("finite_outputs");
  const bool der = rep.wants("state_derivative");
  const int nsw = m.switches();
  const bool held = rep.wants("held_branches", nsw > 0, "the model has no switching functions");
  std::mt19937 g(o.seed);
  std::uniform_real_distribution<double> u(-1, 1), p(0, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = static_cast<std::size_t>(m.state_size());
  const std::vector<ContactRecord>& recs = paper_trajectory();
  std::vector<double> edge(n);
  for (double mu : {0.3, 1.0, 3.0}) {
    for (int k = 0; k < 8 * std::max(1, o.random_states / 12); ++k) {
      const std::size_t rk = g() % recs.size();
      ContactState c = recs[rk].motion.at(0);
      if (k % 3 == 1) c.penetration *= std::pow(10.0, -2 + 2.4 * p(g));
      c.normal_force = (k % 5 == 0) ? 0.05 + p(g) : c.normal_force * std::pow(10.0, -1 + 1.5 * p(g));
      c.mu = mu;
      c.patch_c = (k % 2) ? 2.0 / 3.0 : 3 * 3.14159265358979323846 / 16;
      c.patch_exponent = (k % 2) ? 0.0 : 0.5;
      c.patch_radius = ContactState::contact_radius(c.radius, c.penetration);
      c.slip_velocity = 0.1 * Eigen::Vector2d(u(g), u(g)) * (k % 3 == 0 ? 1e-3 : 1.0);
      c.spin = o.max_spin * 0.1 * u(g) * (k % 7 == 0 ? 10.0 : 1.0);
      const double M_max = c.patch_c * mu * c.normal_force * c.patch_radius;
      c.strain_moment = 1.5 * M_max * Vec3(u(g), u(g), u(g));
      c.strain_stiffness = (k % 4 == 0) ? 0.0 : 0.01 + p(g);
      c.strain_damping = (k % 3 == 0) ? 0.0 : 1e-3 * p(g);
      c.tilt_stiffness = (k % 5 == 1) ? 0.0 : c.strain_stiffness;
      c.tilt_damping = (k % 5 == 1) ? 0.0 : c.strain_damping;
      if (k % 5 == 1) c.strain_moment = c.strain_moment.dot(c.normal) * c.normal;  // spin alone
      c.rotation_rate = o.max_spin * 0.1 * Vec3(u(g), u(g), u(g)) * (k % 7 == 0 ? 10.0 : 1.0);
      c.spin = c.normal.dot(c.rotation_rate);
      no_edges(edge);
      m.state_edges(c, edge);
      std::vector<double> z(n), zd(n, nan), scratch(n, nan);
      for (std::size_t j = 0; j < n; ++j)
        z[j] = 2 * u(g) * (std::isfinite(edge[j]) && edge[j] > 0 ? edge[j] : o.tangential_state_scale);
      const TangentialModel::Result r = m.evaluate(c, z, zd);
      auto where = [&] {
        std::ostringstream at;
        at.precision(6);
        at << "paper t = " << recs[rk].t << " s contact, mu = " << mu << ", f = " << c.normal_force
           << " N, dr = " << c.penetration << " m, v_slip = (" << c.slip_velocity.transpose()
           << ") m/s, omega_rel = (" << c.rotation_rate.transpose() << ") rad/s, M_e = ("
           << c.strain_moment.transpose() << ") N m, "
           << detail::describe_state(z) << " (sample " << k << ", seed " << o.seed << ")";
        return at.str();
      };
      if (fin) {
        bool ok = rep.finite("finite_outputs", "force[0]", r.force[0], where);
        ok &= rep.finite("finite_outputs", "force[1]", r.force[1], where);
        for (int j = 0; j < 3; ++j) {
          ok &= rep.finite("finite_outputs", detail::indexed("moment", j), r.moment(j), where);
          ok &= rep.finite("finite_outputs", detail::indexed("slip_rotation", j), r.slip_rotation(j), where);
        }
        ok &= rep.finite("finite_outputs", "energy", r.energy, where);
        ok &= rep.finite("finite_outputs", "dissipation", r.dissipation, where);
        if (!ok) continue;
      }
      if (der) {
        bool ok = true;
        for (std::size_t j = 0; j < n; ++j)
          ok &= rep.finite("state_derivative", "zdot[" + std::to_string(j) + "]", zd[j], where);
        if (!ok) continue;
      }
      if (held) {  // held on its own branches, the model gives what it gives unheld
        bool ok = true;
        ContactState ch = c;
        for (int j = 0; j < nsw; ++j) {
          const double gj = r.switching[static_cast<std::size_t>(j)];
          ok &= rep.finite("held_branches", detail::indexed("switching", j), gj, where);
          ch.held[static_cast<std::size_t>(j)] = gj > 0 ? 1 : -1;
        }
        if (ok) {
          std::vector<double> zdh(n, nan);
          const TangentialModel::Result rh = m.evaluate(ch, z, zdh);
          auto same = [&](const std::string& what, double a, double b) {
            rep.near("held_branches", what + " held", a, b, 0.0, where);
          };
          for (int j = 0; j < 2; ++j) same(detail::indexed("force", j), r.force[j], rh.force[j]);
          for (int j = 0; j < 3; ++j) {
            same(detail::indexed("moment", j), r.moment(j), rh.moment(j));
            same(detail::indexed("slip_rotation", j), r.slip_rotation(j), rh.slip_rotation(j));
          }
          same("energy", r.energy, rh.energy);
          same("dissipation", r.dissipation, rh.dissipation);
          for (std::size_t j = 0; j < n; ++j) same("zdot[" + std::to_string(j) + "]", zd[j], zdh[j]);
        }
      }
      // What the bodies give the patch, less what goes into the strain.
      const double to_strain = c.strain_moment.dot(c.rotation_rate - r.slip_rotation);
      const double power =
          r.force.dot(c.slip_velocity) + r.moment.dot(c.rotation_rate) - to_strain;
      const double scale = std::abs(r.force.dot(c.slip_velocity)) +
                           std::abs(r.moment.dot(c.rotation_rate)) + std::abs(to_strain) +
                           std::abs(r.dissipation) + 1e-15;
      if (passive)
        rep.at_least("passivity", "dissipation", 0.0, r.dissipation, 1e-12 * scale, where);
      if (conservative) {
        const double h = o.fd_step;
        const detail::Rate dEdt =
            detail::central(m.evaluate(c, detail::advanced(z, zd, h), scratch).energy,
                            m.evaluate(c, detail::advanced(z, zd, -h), scratch).energy, h);
        rep.near("energy_balance", "dE/dt", power - r.dissipation, dEdt.value,
                 o.tolerance * scale + dEdt.roundoff + 1e-14, where);
      }
    }
  }
  return rep.result();
}

/// The kit's checks of a plugin object of any kind (plugin_kinds.hpp): the
/// check of its kind, with the kit's defaults (the paper's hand and its
/// initial setpoint for a controller). Every kind has one: a kind added to
/// the table without a check here does not compile where the kit is built
/// with -Werror=switch (tests/sdk/plugin_kinds_test.cpp), and fails here.
inline ::testing::AssertionResult check_plugin(PluginObject& o, const KitOptions& opt = {}) {
  switch (o.kind()) {
    case PluginKind::Normal:
      return check_normal_model(static_cast<const NormalModel&>(o), opt);
    case PluginKind::Torsion:
      return check_torsion_model(static_cast<const TorsionModel&>(o), opt);
    case PluginKind::Tangential:
      return check_tangential_model(static_cast<const TangentialModel&>(o), opt);
    case PluginKind::Controller: {
      const HandParams hand;
      Setpoint sp;
      sp.grasp_force = 0.5;
      return check_controller(static_cast<const Controller&>(o), hand, sp, opt);
    }
    case PluginKind::Integrator: {
      IntegratorCheckOptions io;
      io.only = opt.only;
      return check_integrator(static_cast<Integrator&>(o), io);
    }
    case PluginKind::Shape:
      return check_shape(static_cast<const Shape&>(o), opt);
  }
  return ::testing::AssertionFailure() << "the test kit has no check for " << to_string(o.kind())
                                       << " plugins";
}

}  // namespace torsim::testing
