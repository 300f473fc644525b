// `torsim run`: one run into an HDF5 file, from the executable, which has no
// HDF5 of its own. The file is written by libtorsim_commands.so
// (torsim_open_run_file(), a RunFileStream), which loads HDF5 and the ~30
// libraries under it, a large share of a short run's process
// (docs/benchmarks.md). That module is loaded on a second thread while the
// run computes (DeferredRunFile, torsim/run_file.hpp), so the run does not
// wait for it, and the same thread then writes the samples to the file as the
// run hands them over.
#include "run_command.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "torsim/config.hpp"
#include "torsim/error.hpp"
#include "torsim/hand_system.hpp"
#include "torsim/registry.hpp"
#include "torsim/run_file.hpp"
#include "torsim/simulation.hpp"
#include "torsim/thread_clock.hpp"
#include "cli.hpp"
#include "command_util.hpp"
#include "run_process.hpp"

namespace torsim::app {
namespace {

/// The ring of samples between the run and the file's thread, at most: more
/// than a short run makes while its file module loads (the whole paper run
/// at a 1 ms grid is 10,001 samples); 16,384 × 736 bytes ≈ 12 MB of
/// address space, touched only as samples come (when it is full, the run
/// waits for the module, or for the file).
constexpr std::size_t kHold = 16384;

/// The file of `torsim run`, opened once libtorsim_commands.so is loaded on
/// DeferredRunFile's thread: started after the plugins are loaded (the
/// dynamic loader takes one dlopen at a time, so the plugins first).
/// `target`: output_target(out), where RunFileStream writes too.
void run_file(std::optional<DeferredRunFile>& into, const std::string& out,
              const std::string& target, const RunConfig::Output& output, const HandParams& hand,
              std::size_t expected) {
  into.emplace(target + ".tmp", std::min(expected, kHold), [=] {
    using Open = RunFileSink* (*)(const std::string&, const RunConfig::Output&, const HandParams&,
                                  std::size_t);
    std::string error;
    const auto open = reinterpret_cast<Open>(commands_module_symbol("torsim_open_run_file", error));
    if (open == nullptr) throw Error(error);
    return DeferredRunFile::Opener(
        [=] { return std::unique_ptr<RunFileSink>(open(out, output, hand, expected)); });
  });
}

/// Wall time per phase of a command, from main() on (`torsim run --timings`).
class Phases {
 public:
  explicit Phases(std::chrono::steady_clock::time_point main_entered) : start_(main_entered) {}
  void mark(const char* name) { marks_.emplace_back(name, std::chrono::steady_clock::now()); }
  void print() const {
    auto last = start_;
    std::printf("  timings (ms)        ");
    for (const auto& [name, at] : marks_) {
      std::printf(" %s %.2f,", name, std::chrono::duration<double, std::milli>(at - last).count());
      last = at;
    }
    std::printf(" since main() %.2f\n",
                std::chrono::duration<double, std::milli>(last - start_).count());
  }

 private:
  std::chrono::steady_clock::time_point start_;
  std::vector<std::pair<const char*, std::chrono::steady_clock::time_point>> marks_;
};

}  // namespace

int run_command(const std::vector<std::string>& args,
                std::chrono::steady_clock::time_point main_entered) {
  namespace po = boost::program_options;
  po::options_description opts("torsim run CONFIG [options]");
  std::string config, out;
  std::vector<std::string> sets;
  opts.add_options()("help,h", "show this help")(
      "output,o", po::value(&out), "HDF5 file to write (default: results/<config name>.h5)")(
      "set", po::value(&sets)->composing(),
      "override a config value: --set key.path=value (repeatable)")("quiet,q", "no progress bar")(
      "timings", "print where the process's time went: plugins found, config, plugins loaded "
                 "and the hand built, the run, the file written");
  const po::variables_map vm = parse(args, opts, "config", 1, &config);
  if (vm.count("help")) {
    std::cout << opts
              << "\nRuns one simulation of CONFIG (a YAML file, e.g. configs/paper.yaml)"
                 " and writes it to HDF5.\n";
    return 0;
  }
  if (config.empty()) {
    std::cerr << "torsim run: a CONFIG file is required (see torsim run --help)\n";
    return 2;
  }
  Phases phases(main_entered);
  std::vector<Override> overrides;
  for (const std::string& s : sets) overrides.push_back(parse_override(s));
  const Registry reg(config_plugin_path(config, overrides));
  phases.mark("plugins found");
  const RunConfig cfg = load_config(config, overrides, reg);
  phases.mark("config read");
  if (!cfg.output.series)
    throw ConfigError(config + ": output.series: false records per-run summaries only, which "
                               "is for studies (torsim study); a run file holds the time series");
  if (out.empty()) out = "results/" + std::filesystem::path(config).stem().string() + ".h5";
  const std::string target = output_target(out);  // a folder or device at -o is refused now
  const std::filesystem::path parent = std::filesystem::path(out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);

  Simulation sim = build_simulation(cfg, reg);
  phases.mark("plugins loaded, hand built");
  {
    std::string names;
    for (const LoadedPlugin& p : loaded_plugins(cfg, reg))
      names += (names.empty() ? "" : ", ") + p.kind + " '" + p.name + "'";
    run_process_loaded(names);
  }
  // The samples go to OUT.tmp as the run computes (renamed onto OUT at the
  // end; removed if the run is interrupted, or by the crash handler).
  // Named to the watching process before it exists: a kill -9 as it is made
  // leaves nothing either (not named if this run may not write it).
  run_process_streams_to(target + ".tmp");
  std::optional<DeferredRunFile> made;
  try {
    run_file(made, out, target, cfg.output, sim.hand->params(), output_sample_count(sim.config));
  } catch (...) {
    run_process_streams_to("");
    throw;
  }
  DeferredRunFile& stream = *made;
  std::snprintf(g_partial_file, sizeof g_partial_file, "%s", stream.temporary().c_str());
  if (stream.replaced_stale())
    std::fprintf(stderr, "torsim run: note: replaced %s, left by a run that was killed\n",
                 stream.temporary().c_str());
  name_the_plugin_on_a_crash();
  // Ctrl-C or SIGTERM: the run stops at its next step and nothing is written
  // (a file being written when it comes is finished first).
  std::signal(SIGINT, on_run_signal);
  std::signal(SIGTERM, on_run_signal);
  RunOptions ro;
  ro.stop = &g_run_stop;
  ro.sink = &stream;
  const bool tty = isatty(STDERR_FILENO) && !vm.count("quiet");
  if (tty) {
    ro.progress = [last = -1](double t, double t_end) mutable {
      const int pct = static_cast<int>(100 * t / t_end);
      if (pct == last) return;
      last = pct;
      const int bar = pct / 4;
      std::fprintf(stderr, "\r  [%.*s%*s] %3d%%  t = %.3f s", bar, "#########################",
                   25 - bar, "", pct, t);
      std::fflush(stderr);
    };
  }
  const double run_cpu0 = thread_cpu_seconds();
  const RunResult r = run_simulation(sim, ro);
  const double run_cpu_ms = 1e3 * (thread_cpu_seconds() - run_cpu0);
  phases.mark("run");
  if (tty) std::fprintf(stderr, "\r%*s\r", 60, "");
  if (g_run_stop) {
    std::fprintf(stderr, "torsim run: interrupted (%s) at t = %g s; nothing written to %s\n",
                 g_run_signal == SIGTERM ? "SIGTERM" : "SIGINT", r.status_time, out.c_str());
    return 128 + g_run_signal;
  }

  RunMetadata meta;
  meta.config_yaml = to_yaml(sim.config);  // effective: placed bases included
  meta.plugins = loaded_plugins(cfg, reg);
  meta.output = cfg.output;
  meta.history = history_line(args, "run");
  phases.mark("metadata");
  stream.file().finish(r, meta);
  g_partial_file[0] = '\0';
  run_process_streams_to("");
  phases.mark("file written");

  const Sample& last = r.final_sample;
  const Vec3 ex = last.virtual_position - last.setpoint.position;
  const double sim_time = r.time.back();
  std::printf("torsim run %s -> %s\n", config.c_str(), out.c_str());
  std::printf("  status               %s at t = %.6g s%s%s\n", to_string(r.status), r.status_time,
              r.status_message.empty() ? "" : ": ", r.status_message.c_str());
  std::printf("  final x~ - x_d       (%.3e, %.3e, %.3e) m  |.| = %.3e m\n", ex.x(), ex.y(), ex.z(),
              ex.norm());
  std::printf("  final theta~ - th_d  %.3e rad\n", last.virtual_attitude - last.setpoint.attitude);
  std::printf("  final f_1, f_2       %.6f N, %.6f N (f_d = %.3f N)\n", last.normal_force[0],
              last.normal_force[1], last.setpoint.grasp_force);
  std::printf("  max |A v|            %.3e m/s\n", r.max_constraint_residual);
  std::printf("  energy audit         max |E + D - E0 - W| = %.3e J (E0 = %.6e J)\n",
              r.max_audit_residual, r.initial_energy);
  std::printf("  wall time            %.3f s (%.2f simulated s per wall s)\n", r.wall_seconds,
              r.wall_seconds > 0 ? sim_time / r.wall_seconds : 0.0);
  std::printf("  integrator           %s: %ld steps, %ld rejected, %ld rhs evaluations",
              cfg.integrator.name.c_str(), r.stats.steps, r.stats.rejected, r.stats.evaluations);
  if (r.stats.jacobians > 0 || r.stats.factorizations > 0)
    std::printf(", %ld Jacobians, %ld factorizations", r.stats.jacobians, r.stats.factorizations);
  if (r.stats.events > 0) std::printf(", %ld switches located", r.stats.events);
  std::printf("\n");
  // A slow run of an explicit integrator (no Jacobians) held back by
  // stability: many rejected or tiny steps. A hint, never a switch.
  const double mean_dt = r.stats.steps > 0 ? sim_time / static_cast<double>(r.stats.steps) : 0;
  if (r.wall_seconds > 1 && r.stats.jacobians == 0 && r.stats.steps > 0 &&
      (r.stats.rejected >= r.stats.steps / 10 || mean_dt < 1e-5))
    std::printf("  hint                 this run looks stiff for %s (%ld steps, %ld rejected, mean "
                "step %.2g s): an implicit integrator suits it, e.g. --set 'integrator={plugin: "
                "radau5, params: {rtol: 1.0e-6, atol: 1.0e-9}}' (README: which integrator)\n",
                cfg.integrator.name.c_str(), r.stats.steps, r.stats.rejected, mean_dt);
  if (vm.count("timings")) {
    phases.print();
    std::printf("  threads              the run's %.2f ms CPU; the file's: its module loaded in %.2f ms "
                "while the run computed (%zu samples held), the samples written in %.2f ms CPU\n",
                run_cpu_ms, stream.load_ms(), stream.held(), stream.write_cpu_ms());
  }
  return r.status == RunStatus::Ok ? 0 : 3;
}

}  // namespace torsim::app
