// A test kit for plugin authors (GoogleTest): one call runs the standard
// checks on a normal model, a torsion model or a controller.
//
//   #include <torsim/testing/model_checks.hpp>
//   TEST(MyModel, PassesTheTorsimChecks) {
//     MyModel m(torsim::default_params(MyModel::params()));
//     EXPECT_TRUE(torsim::testing::check_torsion_model(m));
//   }
//
// What is checked, over a range of penetrations, penetration rates, contact
// frames, angular velocities and model states (a physically consistent
// motion: q(t) = q + t q̇, R(t) = exp(t[ω]) R, Δr(t) = Δr + t Δṙ,
// z(t) = z + t ż):
//   - every output and every state derivative is finite and written;
//   - the dissipation is non-negative;
//   - energy consistency (when `conservative`): the stored energy changes at
//     the rate the model's forces put into it minus what it dissipates,
//       normal:  dE/dt = f Δṙ − D
//       torsion: dE/dt = −(τ_obj·ω + τ_fingerᵀ q̇ − f_n Δṙ) − D
//       controller: dV/dt = u·q̇ + D (u = −∂V/∂q − damping)
//       tangential: dE/dt = F_t·v_slip + M_s σ − D  (D ≥ 0: the patch is passive)
//   - a torsion model whose strain a slipping patch relieves
//     (check_torsion_slip): relieving it by a patch slip δφ changes its
//     energy by −M_s δφ and its moment by −k_φ δφ (spin_strain()).
//     checked by central finite differences of E along the motion.
// A model that is not energy-consistent by design (the paper's ΔJ_ω torsion)
// sets conservative = false and still gets the other checks.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <vector>

#include "torsim/controller.hpp"
#include "torsim/hand.hpp"
#include "torsim/kinematics.hpp"
#include "torsim/normal_model.hpp"
#include "torsim/tangential_model.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim::testing {

struct CheckOptions {
  double radius = 0.015;                                              ///< fingertip radius r [m]
  std::vector<double> penetrations{1e-5, 2e-4, 1.58e-3, 4e-3, 8e-3};  ///< Δr [m]
  std::vector<double> rates{-0.05, -1e-3, 0.0, 1e-3, 0.05};           ///< Δṙ [m/s]
  int random_states = 12;      ///< random frames/velocities/states per (Δr, Δṙ)
  double angular_speed = 3.0;  ///< scale of ω, J_ω q̇ [rad/s]
  double state_scale = 0.3;    ///< scale of the model's states
  unsigned seed = 1;
  double fd_step = 1e-6;     ///< time step of the finite differences [s]
  double tolerance = 1e-6;   ///< relative tolerance of the energy balance
  bool conservative = true;  ///< check the energy balance
  double tangential_state_scale = 2e-4;  ///< scale of a tangential model's states [m, rad]
};

/// A contact moving with constant velocities, evaluated at time t.
struct ContactMotion {
  int finger = 0;
  double radius = 0.015, dr = 1e-3, dr_rate = 0, dr0 = 1e-3;
  double force = 0.5, force_rate = 0;  ///< f_i and its rate [N, N/s]
  Vec3 q = Vec3::Zero(), qdot = Vec3::Zero(), q0 = Vec3::Zero();
  Eigen::Quaterniond R = Eigen::Quaterniond::Identity();
  Vec3 omega = Vec3::Zero();

  ContactState at(double t) const {
    ContactState c;
    c.finger = finger;
    c.radius = radius;
    c.penetration = dr + t * dr_rate;
    c.penetration_rate = dr_rate;
    c.penetration0 = dr0;
    c.normal_force = force + t * force_rate;
    const double wn = omega.norm();
    const Eigen::Quaterniond Rt =
        wn > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(t * wn, omega / wn)) * R : R;
    const Mat3 M = Rt.toRotationMatrix();
    c.normal = M.col(0);
    c.tangent_y = M.col(1);
    c.tangent_z = M.col(2);
    const Vec3 qt = q + t * qdot;
    c.J_omega = omega_jacobian(qt);
    c.J_omega0 = omega_jacobian(q0);
    c.qdot = qdot;
    c.omega_tip = c.J_omega * qdot;
    c.omega_object = omega;
    return c;
  }
};

namespace detail {

inline bool finite(const Vec3& v) {
  return v.allFinite();
}

template <class Model>
std::vector<double> random_state(const Model& m, std::mt19937& g, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> z(static_cast<std::size_t>(m.state_size()));
  for (double& v : z) v = u(g);
  return z;
}

inline ContactMotion random_motion(std::mt19937& g, const CheckOptions& o, double dr, double rate) {
  std::uniform_real_distribution<double> u(-1, 1);
  ContactMotion m;
  m.finger = g() % 2;
  m.radius = o.radius;
  m.dr = dr;
  m.dr_rate = rate;
  m.dr0 = o.penetrations[g() % o.penetrations.size()];
  m.force = 0.5 * (1 + u(g));
  m.force_rate = 2 * u(g);
  m.q = Vec3(2.1 + 0.5 * u(g), -1.6 + 0.5 * u(g), u(g));
  m.q0 = Vec3(2.1 + 0.5 * u(g), -1.6 + 0.5 * u(g), 0);
  m.qdot = o.angular_speed * Vec3(u(g), u(g), u(g));
  m.R = Eigen::Quaterniond(1, 0.3 * u(g), 0.3 * u(g), 0.3 * u(g)).normalized();
  m.omega = o.angular_speed * Vec3(u(g), u(g), u(g));
  return m;
}

inline std::vector<double> advanced(const std::vector<double>& z, const std::vector<double>& zd,
                                    double h) {
  std::vector<double> r(z);
  for (std::size_t i = 0; i < r.size(); ++i) r[i] += h * zd[i];
  return r;
}

inline bool all_finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

/// dE/dt along the motion by a central difference, the step small enough that
/// Δr moves by at most 1e-4 of itself.
template <class Model>
double energy_rate(const Model& m, const ContactMotion& mo, const std::vector<double>& z,
                   const std::vector<double>& zd, std::vector<double>& scratch, double dr,
                   double rate, double fd_step) {
  const double h = std::min(fd_step, 1e-4 * dr / std::max(std::abs(rate), 1e-300));
  const double ep = m.evaluate(mo.at(h), advanced(z, zd, h), scratch).energy;
  const double em = m.evaluate(mo.at(-h), advanced(z, zd, -h), scratch).energy;
  return (ep - em) / (2 * h);
}

/// The state derivative is written and finite, and the dissipation is not negative.
inline ::testing::AssertionResult derivative_and_dissipation(const std::vector<double>& zd,
                                                             double dissipation, double scale,
                                                             const std::string& at) {
  if (!all_finite(zd))
    return ::testing::AssertionFailure() << "state derivative not finite or not written" << at;
  if (dissipation < -1e-12 * scale)
    return ::testing::AssertionFailure() << "negative dissipation " << dissipation << at;
  return ::testing::AssertionSuccess();
}

}  // namespace detail

/// Runs the standard checks on a normal model.
inline ::testing::AssertionResult check_normal_model(const NormalModel& m,
                                                     const CheckOptions& o = {}) {
  std::mt19937 g(o.seed);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double dr : o.penetrations) {
    for (double rate : o.rates) {
      for (int k = 0; k < std::max(1, o.random_states / 4); ++k) {
        ContactMotion mo = detail::random_motion(g, o, dr, rate);
        const std::vector<double> z = detail::random_state(m, g, o.state_scale);
        std::vector<double> zd(z.size(), nan), scratch(z.size(), nan);
        const ContactState c = mo.at(0);
        const NormalModel::Result r = m.evaluate(c, z, zd);
        std::ostringstream at;
        at << " at dr = " << dr << " m, rate = " << rate << " m/s";
        if (!std::isfinite(r.force) || !std::isfinite(r.energy) || !std::isfinite(r.dissipation))
          return ::testing::AssertionFailure() << "non-finite output" << at.str();
        const double scale = std::abs(r.force * rate) + std::abs(r.dissipation) + 1e-12;
        if (auto ok = detail::derivative_and_dissipation(zd, r.dissipation, scale, at.str()); !ok)
          return ok;
        if (!o.conservative) continue;
        const double dEdt = detail::energy_rate(m, mo, z, zd, scratch, dr, rate, o.fd_step);
        const double expected = r.force * rate - r.dissipation;
        // Static consistency: at zero rate, ∂E/∂Δr is the force.
        if (rate == 0 && z.empty()) {
          const double hd = 1e-6 * std::max(dr, 1e-6);
          ContactMotion a = mo, b = mo;
          a.dr = dr + hd;
          b.dr = dr - hd;
          const double dE =
              (m.evaluate(a.at(0), z, scratch).energy - m.evaluate(b.at(0), z, scratch).energy) /
              (2 * hd);
          if (std::abs(dE - r.force) > o.tolerance * std::max(std::abs(r.force), 1e-9))
            return ::testing::AssertionFailure()
                   << "dE/d(dr) = " << dE << " but the force is " << r.force << at.str();
        }
        if (std::abs(dEdt - expected) > o.tolerance * scale + 1e-14)
          return ::testing::AssertionFailure() << "energy balance: dE/dt = " << dEdt
                                               << " but f*rate - D = " << expected << at.str();
      }
    }
  }
  return ::testing::AssertionSuccess();
}

/// Runs the standard checks on a torsion model.
inline ::testing::AssertionResult check_torsion_model(const TorsionModel& m,
                                                      const CheckOptions& o = {}) {
  std::mt19937 g(o.seed);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double dr : o.penetrations) {
    for (double rate : o.rates) {
      for (int k = 0; k < o.random_states; ++k) {
        const ContactMotion mo = detail::random_motion(g, o, dr, rate);
        const std::vector<double> z = detail::random_state(m, g, o.state_scale);
        std::vector<double> zd(z.size(), nan), scratch(z.size(), nan);
        const ContactState c = mo.at(0);
        const TorsionModel::Result r = m.evaluate(c, z, zd);
        std::ostringstream at;
        at << " at dr = " << dr << " m, rate = " << rate << " m/s, sample " << k;
        if (!detail::finite(r.object_torque) || !detail::finite(r.finger_torque) ||
            !std::isfinite(r.normal_force) || !std::isfinite(r.energy) ||
            !std::isfinite(r.dissipation))
          return ::testing::AssertionFailure() << "non-finite output" << at.str();
        const double power = r.object_torque.dot(c.omega_object) + r.finger_torque.dot(c.qdot) -
                             r.normal_force * rate;
        const double scale = std::abs(r.object_torque.dot(c.omega_object)) +
                             std::abs(r.finger_torque.dot(c.qdot)) +
                             std::abs(r.normal_force * rate) + std::abs(r.dissipation) + 1e-15;
        if (auto ok = detail::derivative_and_dissipation(zd, r.dissipation, scale, at.str()); !ok)
          return ok;
        if (!o.conservative) continue;
        const double dEdt = detail::energy_rate(m, mo, z, zd, scratch, dr, rate, o.fd_step);
        if (std::abs(dEdt + power + r.dissipation) > o.tolerance * scale + 1e-14)
          return ::testing::AssertionFailure()
                 << "energy balance: dE/dt = " << dEdt
                 << " but -(power of its forces) - D = " << -power - r.dissipation << at.str();
      }
    }
  }
  return ::testing::AssertionSuccess();
}

/// Runs the standard checks on a controller, on the hand of `hand` (joint data only).
inline ::testing::AssertionResult check_controller(const Controller& ctl, const HandParams& hand,
                                                   const Setpoint& sp, const CheckOptions& o = {}) {
  std::mt19937 g(o.seed);
  std::uniform_real_distribution<double> u(-1, 1);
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
  for (int k = 0; k < o.random_states; ++k) {
    std::array<Vec3, 2> q{Vec3(2.10 + 0.2 * u(g), -1.63 + 0.2 * u(g), u(g)),
                          Vec3(1.04 + 0.2 * u(g), 1.63 + 0.2 * u(g), u(g))};
    std::array<Vec3, 2> qd{Vec3(u(g), u(g), u(g)), Vec3(u(g), u(g), u(g))};
    const Controller::Result r = ctl.evaluate(sense(q, qd), sp, nullptr);
    std::ostringstream at;
    at << " at sample " << k;
    if (!detail::finite(r.u[0]) || !detail::finite(r.u[1]) || !std::isfinite(r.potential) ||
        !std::isfinite(r.dissipation))
      return ::testing::AssertionFailure() << "non-finite output" << at.str();
    if (r.dissipation < 0)
      return ::testing::AssertionFailure() << "negative dissipation " << r.dissipation << at.str();
    if (!o.conservative) continue;
    const double h = o.fd_step;
    std::array<Vec3, 2> qp = q, qm = q;
    for (int i = 0; i < 2; ++i) {
      qp[i] += h * qd[i];
      qm[i] -= h * qd[i];
    }
    const double dVdt =
        (ctl.evaluate(sense(qp, qd), sp).potential - ctl.evaluate(sense(qm, qd), sp).potential) /
        (2 * h);
    const double power = r.u[0].dot(qd[0]) + r.u[1].dot(qd[1]);
    const double scale = std::abs(power) + r.dissipation + std::abs(dVdt) + 1e-15;
    if (std::abs(dVdt + power + r.dissipation) > o.tolerance * scale)
      return ::testing::AssertionFailure()
             << "energy balance: dV/dt = " << dVdt
             << " but -(u.qdot) - D = " << -power - r.dissipation << at.str();
  }
  return ::testing::AssertionSuccess();
}

/// Runs the standard checks on a compliant tangential model, over sliding
/// velocities, spins, normal forces, patch radii, friction coefficients,
/// strain moments inside and outside the limit surface and model states.
inline ::testing::AssertionResult check_tangential_model(const TangentialModel& m,
                                                         const CheckOptions& o = {}) {
  if (m.constraint()) return ::testing::AssertionSuccess();  // rolling: nothing to evaluate
  std::mt19937 g(o.seed);
  std::uniform_real_distribution<double> u(-1, 1), p(0, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = static_cast<std::size_t>(m.state_size());
  for (double mu : {0.3, 1.0, 3.0}) {
    for (int k = 0; k < 8 * o.random_states; ++k) {
      ContactState c;
      c.radius = o.radius;
      c.penetration = o.penetrations[g() % o.penetrations.size()];
      c.normal_force = 0.05 + p(g);
      c.mu = mu;
      c.patch_c = (k % 2) ? 2.0 / 3.0 : 3 * 3.14159265358979323846 / 16;
      c.patch_radius = ContactState::contact_radius(c.radius, c.penetration);
      c.slip_velocity = 0.1 * Eigen::Vector2d(u(g), u(g)) * (k % 3 == 0 ? 1e-3 : 1.0);
      c.spin = o.angular_speed * u(g);
      const double M_max = c.patch_c * mu * c.normal_force * c.patch_radius;
      c.strain_moment = 1.5 * M_max * u(g);
      c.strain_stiffness = (k % 4 == 0) ? 0.0 : 0.01 + p(g);
      std::vector<double> z(n), zd(n, nan), scratch(n, nan);
      for (double& v : z) v = o.tangential_state_scale * u(g);
      const TangentialModel::Result r = m.evaluate(c, z, zd);
      std::ostringstream at;
      at << " at mu = " << mu << ", f = " << c.normal_force << " N, v_slip = ("
         << c.slip_velocity.transpose() << ") m/s, spin = " << c.spin
         << " rad/s, M_s = " << c.strain_moment << " N m, sample " << k;
      if (!r.force.allFinite() || !std::isfinite(r.spin_slip) || !std::isfinite(r.energy) ||
          !std::isfinite(r.dissipation))
        return ::testing::AssertionFailure() << "non-finite output" << at.str();
      const double power = r.force.dot(c.slip_velocity) + c.strain_moment * r.spin_slip;
      const double scale = std::abs(r.force.dot(c.slip_velocity)) +
                           std::abs(c.strain_moment * r.spin_slip) + std::abs(r.dissipation) +
                           1e-15;
      if (auto ok = detail::derivative_and_dissipation(zd, r.dissipation, scale, at.str()); !ok)
        return ok;
      if (!o.conservative) continue;
      const double h = o.fd_step;
      const double dEdt = (m.evaluate(c, detail::advanced(z, zd, h), scratch).energy -
                           m.evaluate(c, detail::advanced(z, zd, -h), scratch).energy) /
                          (2 * h);
      if (std::abs(dEdt - power + r.dissipation) > o.tolerance * scale + 1e-14)
        return ::testing::AssertionFailure() << "energy balance: dE/dt = " << dEdt
                                             << " but F_t.v + M_s sigma - D = "
                                             << power - r.dissipation << at.str();
    }
  }
  return ::testing::AssertionSuccess();
}

/// Checks a torsion model's coupling to a slipping patch (SlipCoupling::Strain):
/// a relief δφ = h (relieve() with σ = 1 over a time h) changes E by −M_s h
/// and M_s by −k_φ h.
inline ::testing::AssertionResult check_torsion_slip(const TorsionModel& m,
                                                     const CheckOptions& o = {}) {
  if (m.slip_coupling() != TorsionModel::SlipCoupling::Strain)
    return ::testing::AssertionFailure() << "the model does not declare a strain a patch relieves";
  std::mt19937 g(o.seed);
  const std::size_t n = static_cast<std::size_t>(m.state_size());
  for (double dr : o.penetrations) {
    for (int k = 0; k < o.random_states; ++k) {
      const ContactMotion mo = detail::random_motion(g, o, dr, 0.0);
      ContactState c = mo.at(0);
      c.omega_object = c.omega_tip;  // no relative rotation: only the relief moves the state
      const std::vector<double> z = detail::random_state(m, g, o.state_scale);
      std::vector<double> zd(n), dz(n, 0.0), scratch(n);
      m.relieve(c, z, 1.0, dz);
      const TorsionModel::SpinStrain ss = m.spin_strain(c, z);
      const double h = 1e-6;
      const double ep = m.evaluate(c, detail::advanced(z, dz, h), scratch).energy;
      const double em = m.evaluate(c, detail::advanced(z, dz, -h), scratch).energy;
      const double dE = (ep - em) / (2 * h);
      const double dM =
          (m.spin_strain(c, detail::advanced(z, dz, h)).moment -
           m.spin_strain(c, detail::advanced(z, dz, -h)).moment) /
          (2 * h);
      std::ostringstream at;
      at << " at dr = " << dr << " m, sample " << k;
      const double tol = o.tolerance * (std::abs(ss.moment) + std::abs(ss.stiffness) + 1e-12);
      if (std::abs(dE + ss.moment) > tol)
        return ::testing::AssertionFailure()
               << "relief: dE/dphi = " << dE << " but -M_s = " << -ss.moment << at.str();
      if (std::abs(dM + ss.stiffness) > tol)
        return ::testing::AssertionFailure()
               << "relief: dM_s/dphi = " << dM << " but -k_phi = " << -ss.stiffness << at.str();
      if (ss.stiffness < 0)
        return ::testing::AssertionFailure() << "negative spin stiffness " << ss.stiffness << at.str();
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace torsim::testing
