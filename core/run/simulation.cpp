#include "torsim/simulation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <sstream>

#include "torsim/error.hpp"
#include "torsim/registry.hpp"
#include "torsim/shape.hpp"

namespace torsim {

namespace {

/// Δr at which the normal model's static force equals f (bisection on [0, r]).
double equilibrium_penetration(const NormalModel& m, double r, double f) {
  if (f <= 0) return 0;
  ContactState c;
  c.radius = r;
  double lo = 0, hi = r;
  std::vector<double> z(static_cast<std::size_t>(m.state_size()), 0.0), dz(z.size(), 0.0);
  auto force = [&](double dr) {
    c.penetration = c.penetration0 = dr;
    return m.evaluate(c, z, dz).force;
  };
  if (force(hi) < f) throw Error("the normal model cannot reach the grasp force at Δr ≤ r");
  for (int i = 0; i < 200 && hi - lo > 1e-16; ++i) {
    const double mid = 0.5 * (lo + hi);
    (force(mid) < f ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

class HandProblem final : public OdeProblem {
 public:
  static constexpr double kBlowUp = 1e6;
  explicit HandProblem(Simulation& sim) : sim_(sim), hand_(*sim.hand) { hand_.hold({}); }
  void derivative(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    if (ramping) setpoint = setpoint_at(sim_, t, n_active);
    if (cached(t, y)) {  // switching() evaluated the hand here already
      dy = cache_dy_;
      return;
    }
    hand_.derivative(setpoint, y, dy);
    if (std::isnan(non_finite_time) && hand_.non_finite().found()) non_finite_time = t;
  }
  /// The plugin output that went non-finite since the last accepted step, for
  /// the message of a run that then fails ("" if none).
  std::string culprit() const {
    if (!hand_.non_finite().found()) return "";
    std::ostringstream m;
    m << hand_.describe(hand_.non_finite()) << ", t = " << non_finite_time << " s";
    return m.str();
  }
  double non_finite_time = std::numeric_limits<double>::quiet_NaN();
  Verdict after_step(double t, Eigen::VectorXd& y) override {
    const Verdict v = check_step(t, y);
    if (v != Verdict::Stop) {  // an accepted step: what its trials met is forgiven
      hand_.clear_non_finite();
      non_finite_time = std::numeric_limits<double>::quiet_NaN();
    }
    return v;
  }
  Verdict check_step(double t, Eigen::VectorXd& y) {
    if (stop_flag != nullptr && stop_flag->load(std::memory_order_relaxed)) {
      stop(RunStatus::Failed, t, "interrupted");
      return Verdict::Stop;
    }
    if (++steps > max_steps) {
      stop(RunStatus::Diverged, t,
           "stopped after max_steps = " + std::to_string(max_steps) + " integrator steps");
      return Verdict::Stop;
    }
    if (!y.allFinite()) {
      const std::string who = culprit();
      if (!who.empty())
        stop(RunStatus::Failed, non_finite_time, who + " (then the state became non-finite)");
      else
        stop(RunStatus::Diverged, t, "the state became non-finite");
      return Verdict::Stop;
    }
    // No physical quantity of the hand comes near 1e6 in SI units (m, rad,
    // m/s, rad/s, J): a state that does has blown up numerically, and would
    // otherwise be reported as a lost contact at an absurd penetration.
    Eigen::Index big = 0;
    if (const double m = y.cwiseAbs().maxCoeff(&big); m > kBlowUp) {
      std::ostringstream msg;
      msg << "the state blew up: |y[" << big << "]| = " << m << " > " << kBlowUp
          << " (numerical instability: a smaller step or an implicit integrator)";
      stop(RunStatus::Diverged, t, msg.str());
      return Verdict::Stop;
    }
    std::array<ContactGeometry, 2> g;
    hand_.contacts(y, g);
    for (int i = 0; i < kFingers; ++i) {
      if (g[i].penetration <= 0) {
        std::ostringstream m;
        m << "finger " << i + 1 << " lost contact with the object (penetration " << g[i].penetration
          << " m)";
        stop(RunStatus::ContactLost, t, m.str());
        return Verdict::Stop;
      }
    }
    if (std::string off = hand_.off_face(g); !off.empty()) {
      stop(RunStatus::ContactLost, t, std::move(off));
      return Verdict::Stop;
    }
    auto q = y.segment<4>(StateLayout::quat);
    const double n = q.norm();
    if (std::abs(n - 1) > 1e-12) {
      q /= n;
      return Verdict::Projected;
    }
    return Verdict::Continue;
  }
  int switches() const override { return hand_.switches(); }
  /// g from an evaluation of the hand, whose derivative is kept for the
  /// integrator's evaluation at the same point that follows an accepted step.
  void switching(double t, const Eigen::VectorXd& y, double* g) override {
    cache_valid_ = false;
    cache_dy_.resize(y.size());  // allocates on the first call only
    derivative(t, y, cache_dy_);
    hand_.last_switching(g);
    cache_t_ = t;
    cache_y_ = y;
    cache_sp_ = setpoint;
    cache_valid_ = true;
  }
  void hold(std::span<const signed char> branch) override {
    hand_.hold(branch);
    cache_valid_ = false;  // another branch: another f
  }
  /// The derivative at (t, y) is the one switching() kept (the same holds).
  bool cached(double t, const Eigen::VectorXd& y) const {
    return cache_valid_ && t == cache_t_ && y == cache_y_ && setpoint == cache_sp_;
  }
  bool time_dependent() const override { return ramping; }
  int quadratures() const override { return 2; }  // dissipated energy, setpoint work (last two)
  std::span<const KinematicPair> kinematic_pairs() const override {
    return HandSystem::kinematic_pairs();
  }
  void stop(RunStatus s, double t, std::string why) {
    status = s;
    time = t;
    message = std::move(why);
  }
  RunStatus status = RunStatus::Ok;
  double time = 0;
  std::string message;
  long steps = 0, max_steps = 0;
  const std::atomic<bool>* stop_flag = nullptr;
  std::size_t n_active = 0;  ///< schedule entries in force in this segment
  bool ramping = false;      ///< a ramp runs in this segment: setpoints follow t
  Setpoint setpoint;         ///< in force (followed per evaluation while ramping)

 private:
  Simulation& sim_;
  HandSystem& hand_;
  bool cache_valid_ = false;
  double cache_t_ = 0;
  Eigen::VectorXd cache_y_, cache_dy_;
  Setpoint cache_sp_;
};

}  // namespace

Simulation build_simulation(const RunConfig& config, const Registry& registry) {
  return build_simulation(config, registry, ControllerOverride{});
}

Simulation build_simulation(const RunConfig& config_given, const Registry& registry,
                            const ControllerOverride& own) {
  Simulation s;
  RunConfig with_own;
  if (own.controller) {
    with_own = config_given;
    with_own.controller = PluginChoice{};
    with_own.controller.name = own.name;
    with_own.controller.kind = PluginKind::Controller;
  }
  const RunConfig& config = own.controller ? with_own : config_given;
  s.config = config;
  for (const PluginKindInfo& k : kPluginKinds) {
    const PluginChoice& c = config.plugin(k.kind);
    if (k.kind == PluginKind::Controller && own.controller)
      s.plugins.set(own.controller, own.name);
    else
      s.plugins.set(registry.create(k.kind, c.name, c.params), c.name);
  }
  const auto normal = s.plugins.get<const NormalModel>();
  check_slip_coupling(*s.plugins.get<const TangentialModel>(), config.tangential.name,
                      *s.plugins.get<const TorsionModel>(), config.torsion.name);
  HandParams& p = s.config.hand;
  const auto shape = s.plugins.get<const Shape>();
  p.object_size = 2 * shape->support(Vec3::UnitX());  // the extent along x (the box's faces at ±W)
  std::array<Vec3, 2> q = config.joints;
  if (config.initial == "ik") {
    // docs/model.md §6: tip centres level with the object's centre, each pressed
    // into its face by Δr_0 (by default the normal model's equilibrium at f_d).
    double dr0 = 0;
    try {
      dr0 = config.initial_penetration
                ? *config.initial_penetration
                : equilibrium_penetration(*normal, p.tip_radius, config.grasp_force);
    } catch (const Error& e) {
      throw Error(config.source + ": task.grasp_force: " + e.what());
    }
    if (config.initial_penetration && !(dr0 > -p.tip_radius && dr0 < p.tip_radius)) {
      std::ostringstream m;
      m << config.source << ": scenario.initial_penetration: " << dr0
        << " m is not within the fingertip radius (|dr| < r = " << p.tip_radius << " m)";
      throw Error(m.str());
    }
    for (int i = 0; i < kFingers; ++i) {
      const double side = i == 0 ? -1.0 : 1.0;
      // The surface point along ∓x of the object (the cube's face centre), with
      // its normal along ∓x: where a shape symmetric about x = 0, y = 0, z = 0
      // has it (shape.hpp); checked, since the placement rests on it.
      double extent = 0;
      Shape::Nearest at;
      try {
        extent = shape->support(Vec3(side, 0, 0));
        at = shape->nearest(Vec3(side * (extent + p.tip_radius), 0, 0));
      } catch (const std::exception& e) {
        throw PluginError(config.source + ": object.shape: " + s.plugins.label(PluginKind::Shape) +
                          " threw while placing the fingertips: " + e.what());
      }
      if (!((at.normal - Vec3(side, 0, 0)).norm() < 1e-9) ||
          !((at.point - Vec3(side * extent, 0, 0)).norm() < 1e-9 * (1 + extent))) {
        std::ostringstream m;
        m << config.source << ": object.shape: the placement (scenario.initial: ik) presses each "
          << "fingertip onto the object along the x axis, but " << config.shape.name
          << "'s surface point there is (" << at.point.transpose() << ") with normal ("
          << at.normal.transpose() << "), not (" << side * extent << " 0 0) with normal ("
          << side << " 0 0): the shape is not symmetric about the object's planes; "
          << "use scenario.initial: joints";
        throw Error(m.str());
      }
      const double reach = extent + p.tip_radius - dr0;
      const Vec3 tip = config.object_position + Vec3(side * reach, 0, 0);
      if (config.approach_angle) {
        // docs/model.md §7: the torsion axis e(a_i) makes β_i with the face's inward
        // normal (+x for finger 1, −x for finger 2): a_1 = β_1, a_2 = π − β_2.
        // The distal links end at the tip, so the elbow is at tip − (l2 + l3) e(a);
        // the base slides along x (its y, z kept) to lie at l1 from the elbow.
        const double beta = (*config.approach_angle)[i];
        const double a = i == 0 ? beta : 3.14159265358979323846 - beta;
        const double L = p.link_length[1] + p.link_length[2], l1 = p.link_length[0];
        const Vec3 elbow = tip - L * Vec3(std::cos(a), std::sin(a), 0);
        const double dy = elbow.y() - p.base[i].y();
        if (std::abs(dy) > l1) {
          std::ostringstream m;
          m << config.source << ": scenario.approach_angle: finger " << i + 1
            << " cannot make beta = " << beta
            << " rad: its elbow would be " << std::abs(dy)
            << " m from the base line, more than l1 = " << l1 << " m";
          throw Error(m.str());
        }
        const double dx = std::sqrt(l1 * l1 - dy * dy);
        // Of the two base positions, the one on the finger's outer side
        // (finger 1's base right of its elbow, finger 2's left: the paper's posture).
        const double bx = elbow.x() + (i == 0 ? dx : -dx);
        p.base[i].x() = bx;
        const double q1 = std::atan2(elbow.y() - p.base[i].y(), elbow.x() - bx);
        q[i] = Vec3(q1, a - q1, config.joints[i](2));
        continue;
      }
      try {
        const Eigen::Vector2d q12 = finger_ik(p, p.base[i], tip, config.joints[i](1));
        q[i] = Vec3(q12(0), q12(1), config.joints[i](2));
      } catch (const Error& e) {
        throw Error(config.source + ": scenario.object_position" +
                    (config.initial_penetration ? std::string(" (with scenario.initial_penetration)")
                                                : std::string()) +
                    ": finger " + std::to_string(i + 1) + " cannot reach its face: " + e.what());
      }
    }
  }
  if (config.initial_noise > 0) {
    std::mt19937_64 gen(config.seed);
    std::normal_distribution<double> n(0, config.initial_noise);
    for (int i = 0; i < kFingers; ++i) q[i](2) += n(gen);
  }
  s.hand = std::make_unique<HandSystem>(p, s.plugins);
  s.hand->initial_state(q, config.object_position, Eigen::Quaterniond::Identity(), s.y0);
  FingerKinematics k[2];
  const FingerInertia in = FingerInertia::from(p);
  for (int i = 0; i < kFingers; ++i) finger_kinematics(p, in, p.base[i], q[i], Vec3::Zero(), k[i]);
  s.initial_setpoint.position = virtual_position(k[0].tip, k[1].tip);
  s.initial_setpoint.attitude = virtual_attitude(k[0].tip, k[1].tip);
  s.initial_setpoint.torsion = {q[0](2), q[1](2)};
  s.initial_setpoint.grasp_force = config.grasp_force;
  if (!s.hand->rolling()) {
    s.hand->initial_tangential_state(setpoint_at(s, 0), s.y0);
  }
  return s;
}

void check_slip_coupling(const TangentialModel& tangential, const std::string& tangential_name,
                         const TorsionModel& torsion, const std::string& torsion_name) {
  if (tangential.constraint() ||
      torsion.slip_coupling() != TorsionModel::SlipCoupling::PatchLaw)
    return;
  throw Error("tangential plugin '" + tangential_name +
              "' lets the patch slip, and torsion plugin '" + torsion_name +
              "' is itself a friction law of the patch: the two cannot be combined. With a "
              "slipping tangential model use a strain torsion model (paper, paper-consistent, "
              "spin-only) or none; or keep tangential 'rolling'");
}

Setpoint setpoint_at(const Simulation& sim, double t) {
  return setpoint_at(sim, t, sim.config.schedule.size());
}

namespace {
/// How long the setpoint computed at t holds (for the output grid's reuse,
/// SettledSetpoint): `settled` when every entry in force is a step or a ramp
/// whose (t − e.t) / e.ramp has reached 1 (blend factor exactly 1, rate
/// exactly 0; the quotient only grows with t), until `until`, when the next
/// entry of the n_active comes into force.
struct Holds {
  bool settled = true;
  double until = std::numeric_limits<double>::infinity();
};

Setpoint schedule_setpoint(const Simulation& sim, double t, std::size_t n_active, Holds* holds) {
  Setpoint sp = sim.initial_setpoint;
  const auto& sched = sim.config.schedule;
  for (std::size_t k = 0; k < n_active && k < sched.size(); ++k) {
    const ScheduleEntry& e = sched[k];
    if (e.t > t) {
      if (holds != nullptr) holds->until = e.t;
      break;
    }
    double s = 1, ds = 0;  // blend factor and its time derivative
    if (e.ramp > 0) {
      const double tau = std::clamp((t - e.t) / e.ramp, 0.0, 1.0);
      if (holds != nullptr && tau < 1) holds->settled = false;
      if (e.shape == RampShape::MinJerk) {
        s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
        ds = tau < 1 ? 30 * tau * tau * (1 - tau) * (1 - tau) / e.ramp : 0;
      } else {
        s = tau;
        ds = tau < 1 ? 1 / e.ramp : 0;
      }
    }
    auto blend = [&](double& v, double& rate, double target) {
      const double from = v;
      v = from + s * (target - from);
      rate = ds * (target - from);
    };
    if (e.position_offset) {
      const Vec3 target = sim.initial_setpoint.position + *e.position_offset;
      for (int a = 0; a < 3; ++a) blend(sp.position(a), sp.position_rate(a), target(a));
    }
    if (e.attitude) blend(sp.attitude, sp.attitude_rate, *e.attitude);
    if (e.torsion)
      for (int i = 0; i < kFingers; ++i) blend(sp.torsion[i], sp.torsion_rate[i], (*e.torsion)[i]);
    if (e.grasp_force) blend(sp.grasp_force, sp.grasp_force_rate, *e.grasp_force);
  }
  return sp;
}
}  // namespace

Setpoint setpoint_at(const Simulation& sim, double t, std::size_t n_active) {
  return schedule_setpoint(sim, t, n_active, nullptr);
}

namespace {
// Samples after t = 0: none for a run of zero length (t_end = 0: the initial
// state is the whole record), else at least the one at t_end.
long output_count(const RunConfig& c) {
  if (!(c.t_end > 0)) return 0;
  return std::max(1L, std::lround(std::ceil(c.t_end / c.output_dt - 1e-9)));
}
double output_time(const RunConfig& c, long k) {
  return std::min(c.t_end, static_cast<double>(k) * c.output_dt);
}

/// setpoint_at(sim, t, n_active) at increasing times t (the output grid),
/// reused while it holds (Holds): the same bits as computing it each time.
class SettledSetpoint {
 public:
  explicit SettledSetpoint(const Simulation& sim) : sim_(sim) {}
  const Setpoint& at(double t, std::size_t n_active) {
    if (holds_.settled && n_active == n_active_ && t < holds_.until) return sp_;
    holds_ = Holds{};
    sp_ = schedule_setpoint(sim_, t, n_active, &holds_);
    n_active_ = n_active;
    return sp_;
  }

 private:
  const Simulation& sim_;
  Setpoint sp_;
  Holds holds_{false, 0};  // nothing computed yet
  std::size_t n_active_ = 0;
};
}  // namespace

void ConvergenceTracker::add(double t, const Sample& s) {
  const std::array<double, ConvergenceRecord::kQuantities> err = {
      (s.virtual_position - s.setpoint.position).norm(),
      std::abs(s.virtual_attitude - s.setpoint.attitude),
      std::abs(s.q[0](2) - s.setpoint.torsion[0]), std::abs(s.q[1](2) - s.setpoint.torsion[1])};
  const std::array<double, ConvergenceRecord::kQuantities> tol = {tol_.position, tol_.attitude,
                                                                   tol_.torsion, tol_.torsion};
  const Setpoint& sp = s.setpoint;
  const std::array<bool, ConvergenceRecord::kQuantities> moved = {
      first_ || sp.position != last_sp_.position, first_ || sp.attitude != last_sp_.attitude,
      first_ || sp.torsion[0] != last_sp_.torsion[0], first_ || sp.torsion[1] != last_sp_.torsion[1]};
  const bool held = !first_ && !moved[0] && !moved[1] && !moved[2] && !moved[3] &&
                    sp.grasp_force == last_sp_.grasp_force;
  if (first_) e0_ = s.energy;
  if (held) {
    const double rise = s.energy - last_energy_;
    rise_ = std::max(rise_, rise);
    if (rise > 1e-8 * std::abs(e0_)) decreasing_ = false;
  }
  for (int k = 0; k < ConvergenceRecord::kQuantities; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    if (moved[i]) {  // measured again from this change
      changed_[i] = t;
      ever_out_[i] = false;
      settled_[i] = t;
    }
    const bool out = !(err[i] <= tol[i]);
    if (out) ever_out_[i] = true;
    if (!out && outside_[i]) settled_[i] = t;  // back inside: settled here, unless it leaves again
    outside_[i] = out;
    error_[i] = err[i];
  }
  last_sp_ = sp;
  last_energy_ = s.energy;
  first_ = false;
}

ConvergenceRecord ConvergenceTracker::finish() const {
  ConvergenceRecord r;
  for (int k = 0; k < ConvergenceRecord::kQuantities; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    r.final_error[i] = first_ ? std::numeric_limits<double>::quiet_NaN() : error_[i];
    r.converged[i] = !first_ && !outside_[i];
    r.settling_time[i] = !r.converged[i] ? std::numeric_limits<double>::quiet_NaN()
                         : ever_out_[i]  ? settled_[i] - changed_[i]
                                         : 0.0;
  }
  r.energy_decreasing = decreasing_;
  r.energy_increase_max = rise_;
  return r;
}

std::vector<double> output_times(const RunConfig& c) {
  const long n = output_count(c);
  std::vector<double> t;
  t.reserve(static_cast<std::size_t>(n + 1));
  t.push_back(0.0);
  for (long k = 1; k <= n; ++k) t.push_back(output_time(c, k));
  return t;
}

std::size_t output_sample_count(const RunConfig& c) {
  return static_cast<std::size_t>(output_count(c) + 1);
}

RunResult run_simulation(Simulation& sim, const RunOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  const RunConfig& c = sim.config;
  HandSystem& hand = *sim.hand;
  Integrator& integ = *sim.plugins.get<Integrator>();
  HandProblem problem(sim);
  problem.max_steps = c.max_steps;
  problem.stop_flag = options.stop;
  RunResult r;
  r.hand = hand.params();
  for (int i = 0; i < kFingers; ++i) r.elastic[static_cast<std::size_t>(i)] = hand.elastic(i);

  const long n_out = output_count(c);
  r.time.reserve(static_cast<std::size_t>(n_out + 1));
  // Breakpoints: steps, and the start and end of each ramp.
  std::vector<double> breaks;
  for (const ScheduleEntry& e : c.schedule) {
    for (double b : {e.t, e.t + e.ramp})
      if (b > 0 && b < c.t_end && (breaks.empty() || b > breaks.back())) breaks.push_back(b);
  }
  auto active_at = [&](double t) {
    std::size_t n = 0;
    while (n < c.schedule.size() && c.schedule[n].t <= t) ++n;
    return n;
  };
  auto ramping_at = [&](double t, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k)
      if (c.schedule[k].ramp > 0 && c.schedule[k].t <= t &&
          t < c.schedule[k].t + c.schedule[k].ramp)
        return true;
    return false;
  };

  const RunResume* const resume = options.resume;
  Eigen::VectorXd y = resume != nullptr ? resume->y : sim.y0;
  double t = resume != nullptr ? resume->t : 0;
  if (resume != nullptr)  // the breakpoints reached before (a step at t is in force)
    breaks.erase(breaks.begin(), std::upper_bound(breaks.begin(), breaks.end(), t));
  problem.n_active = active_at(t);
  problem.ramping = ramping_at(t, problem.n_active);
  problem.setpoint = setpoint_at(sim, t, problem.n_active);
  SampleSink* const sink = options.sink;
  if (sink == nullptr) r.samples.reserve(static_cast<std::size_t>(n_out + 1));
  Sample streamed;  // with a sink: each sample in turn
  SettledSetpoint schedule(sim);
  // The patches' totals, sample by sample (the last sample's report kept).
  std::array<PatchReport, 2> last_patch{};
  std::array<double, 2> last_spin_slip{};
  double last_t = t;
  bool tallied = false;  // a sample before this one (to integrate from)
  auto tally = [&](double tt, const Sample& s) {
    const double h = tt - last_t;
    for (int i = 0; i < kFingers; ++i) {
      const PatchReport &a = last_patch[static_cast<std::size_t>(i)], &b = s.patch[static_cast<std::size_t>(i)];
      PatchTotals& p = r.patch[static_cast<std::size_t>(i)];
      if (tallied) {
        p.sliding_time += 0.5 * h * (double(a.sliding) + double(b.sliding));
        p.tilting_time += 0.5 * h * (double(a.tilting) + double(b.tilting));
        p.slide_distance += 0.5 * h * (a.slide_speed + b.slide_speed);
        p.spin_slip_angle += 0.5 * h * (std::abs(last_spin_slip[static_cast<std::size_t>(i)]) +
                                        std::abs(s.spin_slip[static_cast<std::size_t>(i)]));
        p.tilt_slip_angle += 0.5 * h * (a.tilt_slip + b.tilt_slip);
        if (!a.sliding && b.sliding) ++p.slips;
      }
      last_spin_slip[static_cast<std::size_t>(i)] = s.spin_slip[static_cast<std::size_t>(i)];
    }
    last_patch = s.patch;
    last_t = tt;
    tallied = true;
  };
  ConvergenceTracker convergence(c.convergence);
  auto record = [&](double tt, const Eigen::VectorXd& state) {
    // The schedule's at each sample even outside a ramp: the segment after a
    // ramp starts at e.t + e.ramp, where (t − e.t) / e.ramp can round just
    // below 1, so the setpoint in force there differs in its last bits from
    // the schedule's at the later sample times (OutputGrid test).
    problem.setpoint = schedule.at(tt, problem.n_active);
    r.time.push_back(tt);
    Sample& s = sink != nullptr ? streamed : r.samples.emplace_back();
    hand.sample(problem.setpoint, state, s);
    if (r.time.size() == 1 && resume == nullptr) r.initial_energy = s.energy;
    tally(tt, s);
    convergence.add(tt, s);
    if (sink != nullptr) {
      sink->state(state);
      sink->add(tt, s);
    }
    r.max_constraint_residual = std::max(r.max_constraint_residual, s.constraint_residual);
    r.max_audit_residual =
        std::max(r.max_audit_residual,
                 std::abs(s.energy + s.dissipated - r.initial_energy - s.setpoint_work));
    if (options.progress) options.progress(tt, c.t_end);
  };
  if (resume == nullptr) {
    record(0, y);
  } else {  // its sample was taken: the tally and the audit go on from it
    r.initial_energy = resume->initial_energy;
  }

  // The output grid t_k = min(k dt, t_end), k = 1..n_out, reported by the
  // integrator up to the end of the current segment: strictly before a
  // breakpoint (a sample at the breakpoint itself is taken after the switch,
  // with the new setpoint), up to and including t_end in the last segment.
  struct Grid final : OutputGrid {
    std::function<void(double, const Eigen::VectorXd&)> sink;
    const RunConfig* config = nullptr;
    long k = 1, n_out = 0;
    double limit = 0;
    bool inclusive = false;
    double time() const { return output_time(*config, k); }
    bool pending() const { return k <= n_out; }
    double next() const override {
      if (!pending()) return std::numeric_limits<double>::infinity();
      const double tk = time();
      return tk < limit || (inclusive && tk <= limit) ? tk
                                                      : std::numeric_limits<double>::infinity();
    }
    void report(const Eigen::VectorXd& state) override {
      sink(time(), state);
      ++k;
    }
  } grid;
  grid.sink = record;
  grid.n_out = n_out;
  grid.config = &c;
  if (resume != nullptr) grid.k = resume->next_output;

  auto finish = [&](Integrator::Outcome o) {
    if (o == Integrator::Outcome::Stopped) {
      r.status = problem.status;
      r.status_time = problem.time;
      r.status_message = problem.message;
    } else if (o == Integrator::Outcome::Failed) {
      const std::string who = problem.culprit();
      if (!who.empty()) {  // a plugin's output went non-finite: the integrator could not go on
        r.status = RunStatus::Failed;
        r.status_time = problem.non_finite_time;
        r.status_message = who + " (then the integrator failed: " + integ.failure() + ")";
      } else {
        r.status = RunStatus::Diverged;
        r.status_time = t;
        r.status_message = integ.failure();
      }
    }
  };

  const int work = hand.layout().work;
  try {
    // (t_end = 0: nothing to integrate; the record is the initial sample.)
    for (std::size_t next_break = 0; t < c.t_end; ++next_break) {
      const bool at_break = next_break < breaks.size();
      const double goal = at_break ? breaks[next_break] : c.t_end;
      grid.limit = goal;
      grid.inclusive = !at_break;
      const Integrator::Outcome o = integ.advance(problem, t, y, goal, grid);
      if (o != Integrator::Outcome::Reached) {
        finish(o);
        break;
      }
      if (!at_break) break;
      // A breakpoint: a step makes the controller's potential jump; book it as work.
      const double e_before = hand.energy(setpoint_at(sim, goal, problem.n_active), y);
      problem.n_active = active_at(goal);
      problem.ramping = ramping_at(goal, problem.n_active);
      problem.setpoint = setpoint_at(sim, goal, problem.n_active);
      y(work) += hand.energy(problem.setpoint, y) - e_before;
      integ.restart();
      if (grid.pending() && grid.time() == goal) grid.report(y);
    }
  } catch (const std::exception& e) {
    r.status = dynamic_cast<const std::bad_alloc*>(&e) || dynamic_cast<const OutOfMemoryError*>(&e)
                   ? RunStatus::OutOfMemory
                   : RunStatus::Failed;
    r.status_time = t;
    r.status_message = e.what();
  }
  if (r.status == RunStatus::Ok) r.status_time = t;
  r.stats = integ.stats();
  r.convergence = convergence.finish();
  r.final_state = y;
  r.final_sample = sink != nullptr ? streamed : (r.samples.empty() ? Sample{} : r.samples.back());
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace torsim
