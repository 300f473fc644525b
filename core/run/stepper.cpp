#include "torsim/stepper.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <sstream>
#include <thread>

#include "torsim/error.hpp"
#include "torsim/registry.hpp"

namespace torsim {

/// Spins until `ready()` or for at most 100 µs, before the caller blocks on
/// the condition variable: a step call hands the run over to the run thread
/// and back, and two sleeping-thread wake-ups cost ~20 µs on a VM where one
/// output step of the paper run costs ~3 µs (bench/step_bench.py). A side
/// kept waiting longer (a long step, a slow caller) blocks as before.
template <class Ready>
void handoff(Ready&& ready) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(100);
  for (int i = 1; !ready(); ++i) {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
    if (i % 64 == 0 && std::chrono::steady_clock::now() > until) return;
  }
}

struct Stepper::Impl final : SampleSink {
  RunConfig base_config;  // as given (reset() returns to it)
  RunConfig config;       // with the setpoint changes and the controller in force
  std::shared_ptr<const Registry> registry;
  std::optional<ControllerOverride> controller;
  std::optional<PluginChoice> choice;  // a controller block set by set_controller
  std::optional<Simulation> sim;

  // What the run thread produced (guarded by m).
  std::mutex m;
  std::condition_variable cv;
  std::thread worker;
  double target = 0;
  // Written under m (so a waiter's predicate cannot miss them); atomic so
  // that the other side may spin on them before it blocks (handoff()).
  std::atomic<bool> paused{false}, done{false}, abort{false};
  std::atomic<bool> stop{false};
  std::vector<double> times;
  std::vector<Sample> samples;
  Eigen::VectorXd pending, y;  // the state of the sample being added; of the current one
  long next_output = 1;        // the index of the next output time
  double initial_energy = 0;
  RunResult last;              // the run thread's result (status)
  std::exception_ptr failure;  // what run_simulation threw (the first sample's plugin)

  // ---- SampleSink: called on the run thread.
  void state(const Eigen::VectorXd& s) override { pending = s; }
  void add(double t, const Sample& s) override {
    std::unique_lock<std::mutex> lock(m);
    // Past the time asked for: wait here (this sample not taken yet) until
    // the caller asks for more, or stops this run.
    while (!abort && t > target * (1 + 1e-12) + 1e-15) {
      paused = true;
      cv.notify_all();
      lock.unlock();
      handoff([&] { return !paused || abort; });
      lock.lock();
      cv.wait(lock, [&] { return !paused || abort; });
    }
    if (abort) return;  // a run being stopped takes no more samples
    times.push_back(t);
    samples.push_back(s);
    y = pending;
    if (times.size() == 1) initial_energy = s.energy;
    next_output = static_cast<long>(times.size());  // the index of the next output time
  }

  // ---- the caller's side
  void build() {
    sim.reset();
    sim.emplace(controller ? build_simulation(config, *registry, *controller)
                           : build_simulation(config, *registry));
  }

  /// Starts the run thread (from `resume`, or t = 0) and waits for its first pause.
  void start(const RunResume* resume) {
    {
      std::lock_guard<std::mutex> lock(m);
      paused = done = abort = false;
      stop = false;
      target = resume ? resume->t : 0;
    }
    RunResume r;
    if (resume) r = *resume;
    const bool from = resume != nullptr;
    worker = std::thread([this, r, from] {
      RunOptions o;
      o.sink = this;
      o.stop = &stop;
      if (from) o.resume = &r;
      RunResult res;
      std::exception_ptr error;
      try {
        res = run_simulation(*sim, o);
      } catch (...) {  // the sample at t = 0 is taken outside the integration's guard
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(m);
      if (!abort) last = std::move(res);
      failure = error;
      done = true;
      cv.notify_all();
    });
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return paused || done; });
    if (done && (failure || times.empty())) {  // not even the sample at t = 0
      lock.unlock();
      worker.join();
      if (failure) std::rethrow_exception(failure);
      throw Error("the run failed at t = 0: " + last.status_message);
    }
  }

  /// Stops the run thread (it takes no more samples).
  void halt() {
    if (!worker.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(m);
      abort = true;
      stop = true;
      cv.notify_all();
    }
    worker.join();
  }

  /// Runs `change` (which may rebuild the simulation); if it throws, the
  /// run goes on as before the change, and the error is passed on.
  template <class F>
  void changing(F&& change) {
    const RunConfig old_config = config;
    const auto old_controller = controller;
    const auto old_choice = choice;
    const Eigen::VectorXd old_y = y;
    halt();
    try {
      change();
    } catch (...) {
      config = old_config;
      controller = old_controller;
      choice = old_choice;
      y = old_y;
      build();
      RunResume r{times.back(), y, next_output, initial_energy};
      start(&r);
      throw;
    }
    resume_here();
  }

  /// After a change: the current sample again, and the run from it.
  void resume_here() {
    const double t = times.back();
    Sample s;
    sim->hand->sample(setpoint_at(*sim, t), y, s);
    samples.back() = s;
    RunResume r{t, y, next_output, initial_energy};
    start(&r);
  }
};

Stepper::Stepper(RunConfig config, std::shared_ptr<const Registry> registry,
                 std::optional<ControllerOverride> controller)
    : impl_(std::make_unique<Impl>()) {
  impl_->base_config = config;
  impl_->config = std::move(config);
  impl_->registry = std::move(registry);
  impl_->controller = std::move(controller);
  impl_->build();
  impl_->start(nullptr);
}

Stepper::~Stepper() { impl_->halt(); }

void Stepper::reset() {
  impl_->halt();
  impl_->config = impl_->base_config;
  if (impl_->choice) impl_->config.controller = *impl_->choice;
  impl_->times.clear();
  impl_->samples.clear();
  impl_->last = RunResult{};
  impl_->build();
  impl_->start(nullptr);
}

long Stepper::advance_to(double t, const std::function<bool()>& poll) {
  Impl& d = *impl_;
  std::unique_lock<std::mutex> lock(d.m);
  const std::size_t before = d.times.size();
  if (d.done) return 0;
  d.target = t;
  d.paused = false;
  d.cv.notify_all();
  lock.unlock();
  handoff([&] { return d.paused || d.done; });
  lock.lock();
  while (!d.cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return d.paused || d.done; })) {
    if (poll) {
      lock.unlock();
      const bool stop_now = poll();
      lock.lock();
      if (stop_now) d.target = -1;  // pauses after the next sample
    }
  }
  return static_cast<long>(d.times.size() - before);
}

double Stepper::time() const { return impl_->times.back(); }
bool Stepper::finished() const { return impl_->done; }
RunStatus Stepper::status() const { return impl_->done ? impl_->last.status : RunStatus::Ok; }
double Stepper::status_time() const {
  return impl_->done ? impl_->last.status_time : impl_->times.back();
}
const std::string& Stepper::status_message() const { return impl_->last.status_message; }
const Sample& Stepper::sample() const { return impl_->samples.back(); }
const Eigen::VectorXd& Stepper::state() const { return impl_->y; }
const std::vector<double>& Stepper::times() const { return impl_->times; }
const std::vector<Sample>& Stepper::samples() const { return impl_->samples; }
const Simulation& Stepper::simulation() const { return *impl_->sim; }
const RunConfig& Stepper::config() const { return impl_->config; }

double Stepper::initial_energy() const { return impl_->initial_energy; }

RunResult Stepper::result() const {
  const Impl& d = *impl_;
  RunResult r;
  r.time = d.times;
  r.samples = d.samples;
  r.final_sample = d.samples.back();
  r.hand = d.sim->hand->params();
  for (int i = 0; i < kFingers; ++i) r.elastic[static_cast<std::size_t>(i)] = d.sim->hand->elastic(i);
  r.initial_energy = d.initial_energy;
  r.status = status();
  r.status_time = status_time();
  r.status_message = d.last.status_message;
  r.stats = d.last.stats;
  r.final_state = d.y;
  return r;
}

Setpoint Stepper::setpoint() const { return setpoint_at(*impl_->sim, time()); }

void Stepper::set_state(const Eigen::VectorXd& y, bool keep_work_integral) {
  Impl& d = *impl_;
  if (d.done) throw Error("the run has ended (status " + std::string(to_string(status())) +
                          "): reset() to start again");
  if (y.size() != d.y.size())
    throw Error("the state has " + std::to_string(d.y.size()) + " entries, got " +
                std::to_string(y.size()));
  for (Eigen::Index k = 0; k < y.size(); ++k)
    if (!std::isfinite(y(k))) throw Error("state entry " + std::to_string(k) + " is not finite");
  const double n = y.segment<4>(StateLayout::quat).norm();
  if (std::abs(n - 1) > 1e-9) {
    std::ostringstream m;
    m << "object_quaternion must have norm 1, got " << n;
    throw Error(m.str());
  }
  d.changing([&] {
    const Setpoint sp = setpoint_at(*d.sim, d.times.back());
    Eigen::VectorXd next = y;
    if (!keep_work_integral) {
      const int work = d.sim->hand->layout().work;
      next(work) = d.y(work) + d.sim->hand->energy(sp, y) - d.sim->hand->energy(sp, d.y);
    }
    d.y = next;
  });
}

void Stepper::set_setpoint(ScheduleEntry entry) {
  Impl& d = *impl_;
  if (d.done) throw Error("the run has ended (status " + std::string(to_string(status())) +
                          "): reset() to start again");
  if (!(entry.ramp >= 0 && std::isfinite(entry.ramp)))
    throw Error("ramp must be a time >= 0 [s]");
  d.changing([&] {
    const double t = d.times.back();
    const double e_before = d.sim->hand->energy(setpoint_at(*d.sim, t), d.y);
    entry.t = t;
    auto& sch = d.config.schedule;
    auto at = sch.begin();
    while (at != sch.end() && at->t <= t) ++at;
    sch.insert(at, entry);
    d.build();
    const int work = d.sim->hand->layout().work;
    d.y(work) += d.sim->hand->energy(setpoint_at(*d.sim, t), d.y) - e_before;  // a step's jump
  });
}

void Stepper::set_controller(std::optional<ControllerOverride> controller,
                             std::optional<PluginChoice> choice) {
  Impl& d = *impl_;
  if (d.done) throw Error("the run has ended (status " + std::string(to_string(status())) +
                          "): reset() to start again");
  d.changing([&] {
    const double t = d.times.back();
    const double e_before = d.sim->hand->energy(setpoint_at(*d.sim, t), d.y);
    d.controller = std::move(controller);
    d.choice = std::move(choice);
    d.config.controller = d.choice ? *d.choice : d.base_config.controller;
    d.build();
    if (d.sim->hand->layout().size != d.y.size())
      throw Error("the new controller changes the state's layout");
    const int work = d.sim->hand->layout().work;
    d.y(work) += d.sim->hand->energy(setpoint_at(*d.sim, t), d.y) - e_before;
  });
}

}  // namespace torsim
