// One run of the paper scenario (or any config): builds the hand from a
// config, places it (docs/model.md §6), integrates it on the output grid and
// records every sample, its status and the energy audit.
//
// Setpoint changes of the schedule are breakpoints (a step, or the start and
// end of a ramp): the integrator reaches them exactly and restarts after
// them. The jump of the controller's potential at a step, and its change
// along a ramp (the controller's potential_rate, integrated with the
// state), are booked as work done on the system (setpoint_work), so the
// audit residual
//   E(t) + dissipated(t) − E(0) − setpoint_work(t)
// is zero for an energy-consistent model up to the integration error.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <atomic>

#include "torsim/config.hpp"
#include "torsim/hand_system.hpp"
#include "torsim/integrator.hpp"
#include "torsim/plugin_set.hpp"
#include "torsim/status.hpp"

namespace torsim {

class Registry;

struct Simulation {
  RunConfig config;
  PluginSet plugins;  ///< one object per plugin kind (plugin_kinds.hpp), as the config names them
  std::unique_ptr<HandSystem> hand;
  Eigen::VectorXd y0;
  Setpoint initial_setpoint;  ///< x_d = x̃(0), θ_d = θ̃(0), q_i3d = q_i3(0), f_d
};

/// Creates the plugins named in the config and the initial state. Throws
/// torsim::Error if the fingers cannot reach the requested placement.
TORSIM_API Simulation build_simulation(const RunConfig& config, const Registry& registry);

/// A controller object supplied by the caller instead of the config's plugin
/// (e.g. a controller written in Python): `name` is what messages and the
/// resolved config call it. The config's controller block is not used.
struct ControllerOverride {
  std::shared_ptr<Controller> controller;
  std::string name;
};
/// The same with the caller's controller.
TORSIM_API Simulation build_simulation(const RunConfig& config, const Registry& registry,
                                       const ControllerOverride& controller);

/// Throws torsim::Error if a slipping tangential model meets a torsion model
/// that is itself a friction law of the patch (TorsionModel::SlipCoupling).
TORSIM_API void check_slip_coupling(const TangentialModel& tangential,
                                    const std::string& tangential_name,
                                    const TorsionModel& torsion, const std::string& torsion_name);

/// The setpoints in force at time t and their rates: schedule entries with
/// t_e ≤ t applied in order, a ramp blending from the previous values over
/// [t_e, t_e + ramp] (linear, or minimum-jerk 10τ³ − 15τ⁴ + 6τ⁵).
TORSIM_API Setpoint setpoint_at(const Simulation& sim, double t);
/// The same with only the first n_active entries of the schedule.
TORSIM_API Setpoint setpoint_at(const Simulation& sim, double t, std::size_t n_active);


/// What a run's slipping patch did at one contact over the run, from its
/// output samples (the trapezoid rule; a slip shorter than the grid's step
/// may fall between samples). All zero for `rolling`.
struct PatchTotals {
  double sliding_time = 0;     ///< time the friction pair was on its surface [s]
  double tilting_time = 0;     ///< time the in-plane moment was at its bound [s]
  double slide_distance = 0;   ///< ∫ the slider's sliding speed [m]
  double spin_slip_angle = 0;  ///< ∫ |σ_n| [rad]
  double tilt_slip_angle = 0;  ///< ∫ |σ_t| [rad]
  long slips = 0;              ///< stick → slide transitions between samples
};

/// How a run's controlled quantities settled on their setpoints, and whether
/// the closed-loop energy E (kinetic + the controller's potentials + the
/// contact potentials, the strain included: the function the paper's
/// stability argument uses) decreased while the setpoints held. From the
/// output samples; the tolerances are the config's convergence.*.
struct ConvergenceRecord {
  /// x̃ (|x̃ − x_d|), θ̃ (|θ̃ − θ_d|), q_13, q_23 (|q_i3 − q_i3d|), in that order.
  static constexpr int kQuantities = 4;
  /// From the last change of the quantity's setpoint (the end of a ramp, a
  /// step's sample, t = 0) to the first sample after which its error stayed
  /// within the tolerance (0 if it never left it); NaN when the error is
  /// outside at the last sample (not converged) [s].
  std::array<double, kQuantities> settling_time{};
  std::array<bool, kQuantities> converged{};
  std::array<double, kQuantities> final_error{};
  /// E never rose by more than 1e-8 E(0) (integration noise) from one sample
  /// to the next while every setpoint held; the largest rise there [J].
  bool energy_decreasing = true;
  double energy_increase_max = 0;
};

/// Folds the output samples into a ConvergenceRecord (run_simulation does).
class TORSIM_API ConvergenceTracker {
 public:
  explicit ConvergenceTracker(const RunConfig::Convergence& tolerances) : tol_(tolerances) {}
  void add(double t, const Sample& s);
  ConvergenceRecord finish() const;

 private:
  RunConfig::Convergence tol_;
  bool first_ = true;
  Setpoint last_sp_;
  double last_energy_ = 0, e0_ = 0;
  std::array<double, ConvergenceRecord::kQuantities> changed_{}, settled_{}, error_{};
  std::array<bool, ConvergenceRecord::kQuantities> outside_{}, ever_out_{};
  bool decreasing_ = true;
  double rise_ = 0;
};

struct RunResult {
  std::vector<double> time;
  std::vector<Sample> samples;  ///< every output sample (none when RunOptions::sink takes them)
  Sample final_sample;          ///< the last output sample (also with a sink)
  RunStatus status = RunStatus::Ok;  ///< ok, contact_lost, diverged, failed, out_of_memory (status.hpp)
  double status_time = 0;
  std::string status_message;
  Integrator::Stats stats;
  double wall_seconds = 0;
  double max_constraint_residual = 0;  ///< max ‖A v‖ over the samples [m/s]
  double max_audit_residual = 0;       ///< max |E + D − E0 − W| [J]
  double initial_energy = 0;
  Eigen::VectorXd final_state;
  HandParams hand;  ///< the hand the run used (friction_demand() of its samples)
  std::array<ContactState::Elastic, 2> elastic;  ///< each patch's elastic constants at t = 0
  std::array<PatchTotals, 2> patch;               ///< each patch over the run
  ConvergenceRecord convergence;                  ///< settling and the energy's decrease
};

/// Takes a run's output samples as they are taken (RunOptions::sink), e.g.
/// straight to a file: the run then holds none of them (RunResult::samples
/// stays empty). add() is called in time order, once per output time, from
/// the thread running the run; it must not throw (record a failure and
/// report it when the caller finishes the sink).
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void add(double t, const Sample& s) = 0;
  /// The state the next add() samples, just before it (default: unused).
  virtual void state(const Eigen::VectorXd& y) { (void)y; }
};

/// Where a run continues from (torsim::Stepper): the state at the output
/// time t, whose sample was taken already, the index of the next output
/// time, and E(0) of the run (for the audit).
struct RunResume {
  double t = 0;
  Eigen::VectorXd y;
  long next_output = 1;
  double initial_energy = 0;
};

struct RunOptions {
  /// Called after each output sample with (t, t_end).
  std::function<void(double, double)> progress;
  /// Polled after every integrator step: when it reads true the run stops
  /// (status failed, "interrupted"); e.g. set by a SIGINT/SIGTERM handler.
  const std::atomic<bool>* stop = nullptr;
  /// Where the samples go (not kept in RunResult::samples); nullptr: kept.
  SampleSink* sink = nullptr;
  /// Continue from a sample instead of starting at t = 0 (nullptr: start).
  const RunResume* resume = nullptr;
};

/// The output times of a run: 0, then min(k output.dt, t_end) for k = 1, 2, ...
/// up to t_end (what run_simulation records when the run reaches t_end).
TORSIM_API std::vector<double> output_times(const RunConfig& c);
/// output_times(c).size(), without forming them.
TORSIM_API std::size_t output_sample_count(const RunConfig& c);

/// Integrates the simulation to config.t_end (or until it stops).
TORSIM_API RunResult run_simulation(Simulation& sim, const RunOptions& options = {});

}  // namespace torsim
