// A run that the caller advances in steps (torsim.Simulation in Python):
// reset, advance to a time, read and set the state, change the setpoint or
// the controller between steps.
//
// The run is run_simulation() itself, on a thread of its own that pauses in
// its sample sink at the first output time past the one the caller asked
// for (that sample computed, not taken): stepping along the output grid is
// the whole run, bit for bit (the integrator takes the same steps; its dense
// output gives the same samples). The run is thus computed up to one output
// time ahead of the current sample (a Python controller is called there).
// Time advances on the output grid (output.dt): advance_to(t) stops at the
// last output time ≤ t.
//
// A change between steps (set_state, set_setpoint, set_controller) stops
// that run and continues from the current sample (RunOptions::resume):
//   - set_setpoint: a step (or a ramp) of the schedule at the current time,
//     added to the config's task.schedule; the jump of the controller's
//     potential is booked as work, as for a step of the schedule;
//   - set_controller: the controller replaced (the jump of its potential
//     booked as work);
//   - set_state: the state replaced; the change of the energy is booked as
//     work done on the system (so the energy audit stays closed), unless the
//     caller sets the work integral itself.
// The current sample is taken again after a change (with the new setpoint,
// controller or state), as a whole run with that schedule records it.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "torsim/simulation.hpp"

namespace torsim {

class TORSIM_API Stepper {
 public:
  /// The run of `config` with the plugins of `registry` (kept alive by the
  /// caller), or with the caller's controller. Takes the sample at t = 0.
  Stepper(RunConfig config, std::shared_ptr<const Registry> registry,
          std::optional<ControllerOverride> controller = std::nullopt);
  ~Stepper();
  Stepper(const Stepper&) = delete;
  Stepper& operator=(const Stepper&) = delete;

  /// Back to t = 0 with the config's own schedule (setpoint changes dropped)
  /// and the controller in force.
  void reset();
  /// Advances to the last output time ≤ t (the run's end at most); returns
  /// the samples taken. `poll` is called every ~50 ms while it waits (true:
  /// stop at the next output time, e.g. on Ctrl-C).
  long advance_to(double t, const std::function<bool()>& poll = {});

  double time() const;     ///< of the current sample
  bool finished() const;   ///< the run ended (t_end, or stopped early)
  RunStatus status() const;
  double status_time() const;
  const std::string& status_message() const;
  /// The current sample and state (after the last advance or change).
  const Sample& sample() const;
  const Eigen::VectorXd& state() const;
  /// Every sample since the start (or reset), in time order.
  const std::vector<double>& times() const;
  const std::vector<Sample>& samples() const;
  /// E(0) of the run (the audit's reference).
  double initial_energy() const;
  /// A RunResult of the samples so far (for the run file's variables).
  RunResult result() const;

  /// Replaces the state (same layout; every entry finite, the quaternion of
  /// norm 1); see the header for the work booked. Throws Error otherwise.
  void set_state(const Eigen::VectorXd& y, bool keep_work_integral = false);
  /// The setpoint in force at time().
  Setpoint setpoint() const;
  /// A schedule entry at time() (its t is set here): the new values from now
  /// on (a step), or reached over entry.ramp seconds.
  void set_setpoint(ScheduleEntry entry);
  /// The caller's controller; or, without one, the plugin `choice` (a
  /// config's controller block, validated by the caller's load_config), or
  /// the config's own block when neither is given.
  void set_controller(std::optional<ControllerOverride> controller,
                      std::optional<PluginChoice> choice = std::nullopt);

  const Simulation& simulation() const;
  const RunConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace torsim
