// The CLI's commands that read or write HDF5 files (study, merge, status,
// view) and the file of `torsim run`: the module libtorsim_commands.so, which
// `torsim` (main.cpp) loads only when one of them is named, so that HDF5 and
// its libraries are loaded only then (`torsim run`, run_command.cpp, loads it
// on a second thread while its run computes). Two entry points:
// torsim_command() and torsim_open_run_file().
#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <unistd.h>

#include <boost/program_options.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#include "run_record.hpp"
#include "study_file.hpp"
#include "torsim/config.hpp"
#include "torsim/error.hpp"
#include "torsim/hand_system.hpp"
#include "torsim/registry.hpp"
#include "torsim/run_file.hpp"
#include "torsim/run_writer.hpp"
#include "torsim/simulation.hpp"
#include "cli.hpp"
#include "command_util.hpp"
#include "progress.hpp"
#include "signals.hpp"
#include "torsim/study.hpp"
#include "torsim/video.hpp"
#include "torsim/view.hpp"

namespace po = boost::program_options;
using namespace torsim;
using namespace torsim::app;

namespace {
int cmd_study(const std::vector<std::string>& args) {
  po::options_description opts("torsim study STUDY [options]");
  std::string study, out, shard = "1/1", cache_dir, round_command;
  long refine_round = -1;
  // TORSIM_STUDY_ISOLATION sets the default (e.g. thread, to debug a study in one process).
  const char* iso_env = std::getenv("TORSIM_STUDY_ISOLATION");
  std::string isolation = iso_env && *iso_env ? iso_env : "process";
  int jobs = 0;
  double run_timeout = -1, run_memory = -1;
  std::vector<std::string> sets;
  opts.add_options()("help,h", "show this help")(
      "set", po::value(&sets)->composing(),
      "override a value of every run's config: --set key.path=value (repeatable; not a swept key)")(
      "output,o", po::value(&out), "study file to write (default: results/<study name>.h5)")(
      "jobs,j", po::value(&jobs), "parallel workers (default: all cores)")(
      "resume", "finish an interrupted study (its FILE.parts folder)")(
      "retry-failed", "with --resume: run again the runs that failed, crashed, timed out or ran "
                      "out of memory")(
      "isolation", po::value(&isolation),
      "process (default): each run in a worker process, a crash or hang costs that run only; "
      "thread: worker threads, no containment (default: $TORSIM_STUDY_ISOLATION, else process)")(
      "run-timeout", po::value(&run_timeout),
      "seconds a run may take before it is killed and recorded as timeout (default: the "
      "study's limits.run_seconds, 3600; 0: none)")(
      "run-memory", po::value(&run_memory),
      "MB of address space a run may use, past which it is recorded as out_of_memory (default: "
      "the study's limits.run_memory_mb, or what the process may use — cgroup, RLIMIT_AS, RAM — "
      "over the workers started)")(
      "shard", po::value(&shard), "run only shard K of N (runs with index % N == K-1)")(
      "cache", po::value(&cache_dir),
      "reuse runs computed before (same resolved config, plugins, torsim) from DIR, and keep "
      "new ones there")(
      "refine-round", po::value(&refine_round),
      "combine: refine: run shard K/N (--shard) of round R's runs into the output, the rounds "
      "before replayed from --cache (a task of a sharded refinement: studies/slurm-task.sh)")(
      "round-command", po::value(&round_command),
      "combine: refine: before each round R run the shell command `CMD R`, which puts round R's "
      "runs into the cache (--cache; e.g. --refine-round tasks on a cluster); the round is then "
      "read from it")(
      "plan", "print what the study runs (its combine, its number of runs) and exit")(
      "quiet,q", "no progress output");
  const po::variables_map vm = parse(args, opts, "study", 1, &study);
  if (vm.count("help")) {
    std::cout
        << opts
        << "\nRuns every point of STUDY (a YAML file, e.g. studies/smoke.yaml) on N workers"
           " into one HDF5 file (torsim-study/1). Kill it at any time: --resume finishes it.\n";
    return 0;
  }
  if (study.empty()) {
    std::cerr << "torsim study: a STUDY file is required (see torsim study --help)\n";
    return 2;
  }
  if (vm.count("jobs") && jobs < 1) {
    std::cerr << "torsim study: --jobs must be at least 1, got " << jobs
              << " (leave it out for all cores)\n";
    return 2;
  }
  StudyOptions o;
  if (isolation == "thread") {
    o.isolation = StudyOptions::Isolation::Thread;
    if (vm.count("run-timeout") || vm.count("run-memory")) {
      std::cerr << "torsim study: --run-timeout and --run-memory need --isolation process (a "
                   "thread cannot be stopped)\n";
      return 2;
    }
  } else if (isolation != "process") {
    std::cerr << "torsim study: --isolation (or TORSIM_STUDY_ISOLATION) expects process or "
                 "thread, got '"
              << isolation << "'\n";
    return 2;
  }
  // The ranges of limits.run_seconds and limits.run_memory_mb (NaN and inf fail both tests).
  if ((vm.count("run-timeout") && !(run_timeout >= 0 && run_timeout <= 1e9)) ||
      (vm.count("run-memory") && !(run_memory >= 0 && run_memory <= 1e12))) {
    std::cerr << "torsim study: --run-timeout takes 0 (no limit) to 1e9 s and --run-memory 0 "
                 "(the default share) to 1e12 MB\n";
    return 2;
  }
  if (vm.count("jobs") && jobs > kMaxJobs) {
    std::cerr << "torsim study: --jobs " << jobs << " is more than the " << kMaxJobs
              << " workers a study starts at most\n";
    return 2;
  }
  if (vm.count("retry-failed") && !vm.count("resume")) {
    std::cerr << "torsim study: --retry-failed goes with --resume\n";
    return 2;
  }
  o.run_timeout = run_timeout;
  o.run_memory_mb = run_memory;
  o.retry_failed = vm.count("retry-failed") > 0;
  for (const std::string& s : sets) o.sets.push_back(parse_override(s));
  o.history = history_line(args, "study");
  o.cache = cache_dir;
  o.jobs = jobs;
  o.resume = vm.count("resume") > 0;
  if (!vm.count("quiet")) o.progress = app::study_progress_printer(isatty(STDERR_FILENO));
  int used = 0;
  if (std::sscanf(shard.c_str(), "%ld/%ld%n", &o.shard_k, &o.shard_n, &used) != 2 ||
      used != static_cast<int>(shard.size()) || o.shard_n < 1 || o.shard_k < 1 ||
      o.shard_k > o.shard_n) {
    std::cerr << "torsim study: --shard expects K/N with 1 <= K <= N, got '" << shard << "'\n";
    return 2;
  }
  const StudySpec spec = load_study(study);
  if (vm.count("plan")) {
    const double n = run_count(spec);
    if (spec.combine == "refine")
      std::printf("combine: refine, in rounds, at most %.0f runs in all (round 0: %.0f)\n", n,
                  std::pow(static_cast<double>(spec.refine.initial),
                           static_cast<double>(spec.axes.size())));
    else
      std::printf("combine: %s, %.0f runs\n", spec.combine.c_str(), n);
    return 0;
  }
  if (vm.count("refine-round") && (refine_round < 0 || spec.combine != "refine")) {
    std::cerr << "torsim study: --refine-round takes a round (0, 1, ...) of a combine: refine "
                 "study\n";
    return 2;
  }
  if (vm.count("round-command") && (round_command.empty() || spec.combine != "refine")) {
    std::cerr << "torsim study: --round-command takes a command, for a combine: refine study\n";
    return 2;
  }
  o.refine_round = refine_round;
  o.round_command = round_command;
  const Registry reg(study_plugin_path(spec, o.sets));
  if (out.empty())
    out = "results/" + std::filesystem::path(study).stem().string() +
          (o.shard_n > 1 ? "-shard" + std::to_string(o.shard_k) + "of" + std::to_string(o.shard_n)
                         : "") +
          ".h5";
  output_target(out);  // a folder or device at -o is refused before any run
  const std::filesystem::path parent = std::filesystem::path(out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  o.output = out;
  name_the_plugin_on_a_crash();
  StudyReport r;
  {
    // Ctrl-C, or SIGTERM (Slurm's cancel and time limit): the runs in
    // progress finish, what is done is kept (exit 130 / 143 below).
    app::StopOnSignals signals;
    o.stop = signals.flag();
    o.stop_signal = signals.signal();
    o.abandon = signals.abandon();
    r = run_study(spec, o, reg);
  }
  if (r.finished_before) {
    std::printf("torsim study %s: %s is complete, nothing to resume\n", study.c_str(), out.c_str());
    return 0;
  }
  if (r.interrupted) {
    std::printf(
        "torsim study %s: interrupted (%s) with %ld of %ld runs done (kept in %s.parts); "
        "run again with --resume to finish\n",
        study.c_str(), r.signal == SIGTERM ? "SIGTERM" : "SIGINT", r.run + r.skipped, r.total,
        out.c_str());
    std::fflush(stdout);
    return 128 + (r.signal ? r.signal : SIGINT);
  }
  std::printf("torsim study %s -> %s\n", study.c_str(), out.c_str());
  std::printf("  runs                 %ld (%ld run now, %ld resumed), %ld not ok\n", r.total, r.run,
              r.skipped, r.failed);
  if (r.retried) std::printf("  retried              %ld failed runs of the earlier attempt\n", r.retried);
  if (r.crashed + r.timed_out + r.out_of_memory > 0)
    std::printf("  contained faults     %ld crashed, %ld timeout, %ld out_of_memory (see the "
                "status and status_message variables)\n",
                r.crashed, r.timed_out, r.out_of_memory);
  if (!o.cache.empty())
    std::printf("  run cache            %ld of the %ld from %s%s\n", r.cached, r.run, o.cache.c_str(),
                r.cache_damaged ? (", " + std::to_string(r.cache_damaged) +
                                   " damaged entries recomputed")
                                      .c_str()
                                : "");
  std::printf(
      "  wall time            %.2f s (runs %.2f s, HDF5 writing %.3f s CPU = %.1f %% of the "
      "wall)\n",
      r.wall_seconds, r.run_seconds, r.hdf5_seconds,
      r.wall_seconds > 0 ? 100 * r.hdf5_seconds / r.wall_seconds : 0.0);
  for (std::size_t k = 0; k < r.rounds.size(); ++k)
    std::printf("  round %-2zu             %ld runs (%ld from the cache), wall %.2f s, runs %.2f s\n",
                k, r.rounds[k].runs, r.rounds[k].cached, r.rounds[k].wall_seconds,
                r.rounds[k].run_seconds);
  if (!o.round_command.empty())
    std::printf("  round commands       left %ld runs out of the cache (computed here)\n",
                r.computed_here);
  return 0;
}

int cmd_status(const std::vector<std::string>& args) {
  po::options_description opts("torsim status STUDY [options]");
  std::string study, dir = "results";
  std::vector<std::string> sets;
  long shards = 1;
  opts.add_options()("help,h", "show this help")(
      "shards", po::value(&shards), "the number of shards it was split into (default 1)")(
      "dir", po::value(&dir), "where its files are (default: results)")(
      "set", po::value(&sets)->composing(),
      "the --set the study was run with (they are part of its identity)")(
      "metrics", "list the per-run numbers a study file records (units, long name) and exit");
  const po::variables_map vm = parse(args, opts, "study", 1, &study);
  if (vm.count("metrics")) {  // the study file's declarations (study_file.cpp, run_numbers())
    for (const study_detail::StudyNumber& n : study_detail::study_metrics())
      std::printf("%-24s %-4s %s\n", (std::string(n.name) + (n.per_finger ? "_1, _2" : "")).c_str(),
                  n.units, n.long_name);
    for (const RunNumber& n : run_numbers(RunResult{}))
      std::printf("%-24s %-4s %s\n", n.name, n.units, n.long_name);
    return 0;
  }
  if (vm.count("help")) {
    std::cout << opts
              << "\nWhat is done, failed and missing of a study, per shard, from its files and "
                 "parts.\nExit 0 when every run is done, 3 when runs are missing.\n";
    return 0;
  }
  if (study.empty() || shards < 1) {
    std::cerr << "torsim status: give the STUDY file (and --shards N >= 1)\n";
    return 2;
  }
  const StudySpec spec = load_study(study);
  std::vector<Override> overrides;
  for (const std::string& s : sets) overrides.push_back(parse_override(s));
  if (spec.combine == "refine") {
    // A refinement's runs are not known before it runs: its state is its file,
    // its folder of rounds (local) or its cluster layout (studies/slurm-submit.sh),
    // and the runs its cache holds.
    namespace fs = std::filesystem;
    const std::string name = fs::path(study).stem().string();
    const fs::path file = fs::path(dir) / (name + ".h5");
    std::printf("torsim status %s in %s/ (combine: refine: its runs are decided round by round)\n",
                study.c_str(), dir.c_str());
    auto runs_in = [](const fs::path& cache) {
      long n = 0;
      std::error_code ec;
      for (auto it = fs::recursive_directory_iterator(cache, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
        if (it->path().extension() == ".run") ++n;
      return n;
    };
    const fs::path local = file.string() + ".refine", cluster = fs::path(dir) / (name + ".cache");
    if (fs::exists(file) && !fs::exists(local)) {
      // (its study_yaml is the study's text, then the refinement's note on its rounds)
      const study_detail::StudyIdentity id = study_detail::read_identity(file.string());
      if (id.yaml.rfind(spec.text, 0) != 0) {
        std::printf("  %s is ANOTHER STUDY'S (%s): remove it, or look in another --dir\n",
                    file.string().c_str(), id.file.c_str());
        return 3;
      }
      const std::vector<std::string> st = study_detail::file_statuses(file.string());
      const long ok = std::count(st.begin(), st.end(), std::string("ok"));
      std::printf("  done: %s, %zu runs (%ld ok, %zu not ok)\n", file.string().c_str(), st.size(),
                  ok, st.size() - static_cast<std::size_t>(ok));
      return 0;
    }
    if (fs::exists(local))
      std::printf("  in progress (%s): %ld runs finished in its cache; `torsim study %s -o %s "
                  "--resume` goes on\n",
                  local.string().c_str(), runs_in(local / "cache"), study.c_str(),
                  file.string().c_str());
    if (fs::exists(cluster))
      std::printf("  runs finished in the shared cache %s: %ld (slurm-submit.sh again resumes a "
                  "stopped driver)\n",
                  cluster.string().c_str(), runs_in(cluster));
    if (!fs::exists(local) && !fs::exists(cluster)) std::printf("  not started\n");
    return 3;
  }
  const std::vector<ShardState> st = study_state(spec, dir, shards, overrides);
  long runs = 0, missing = 0;
  std::printf("torsim status %s in %s/\n", study.c_str(), dir.c_str());
  std::printf("  %-7s %6s %6s %7s %7s %8s  %s\n", "shard", "runs", "ok", "not ok", "failed",
              "missing", "state");
  for (const ShardState& s : st) {
    runs += s.runs;
    missing += s.missing();
    const std::string where = std::filesystem::path(s.file).filename().string();
    const std::string state = !s.other_study.empty() ? "ANOTHER STUDY'S: " + s.other_study
                              : s.finished               ? "done (" + where + ")"
                              : s.in_progress ? "interrupted (" + where + ".parts): resume it"
                                              : "not started";
    std::printf("  %-7s %6ld %6ld %7ld %7ld %8ld  %s\n",
                (std::to_string(s.k) + "/" + std::to_string(s.n)).c_str(), s.runs, s.ok,
                s.not_ok, s.failed, s.missing(), state.c_str());
  }
  std::printf("  %ld of %ld runs done, %ld missing\n", runs - missing, runs, missing);
  if (std::any_of(st.begin(), st.end(), [](const ShardState& s) { return !s.other_study.empty(); }))
    std::printf("  files of another study count as missing: `torsim study --resume` refuses them; "
                "remove them, or look in another --dir (or give the --set it was run with)\n");
  if (std::none_of(st.begin(), st.end(), [](const ShardState& s) {
        return s.finished || s.in_progress || !s.other_study.empty();
      })) {
    // Nothing of this split: say if the folder holds another split of the study.
    const std::string name = std::filesystem::path(study).stem().string();
    std::set<long> splits;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      const std::string f = e.path().filename().string();
      long k = 0, n = 0;
      int used = 0;
      if (f == name + ".h5" || f == name + ".h5.parts") splits.insert(1);
      else if (f.rfind(name + "-shard", 0) == 0 &&
               std::sscanf(f.c_str() + name.size() + 6, "%ldof%ld.h5%n", &k, &n, &used) == 2 && used > 0)
        splits.insert(n);
    }
    splits.erase(shards);
    for (long n : splits)
      std::printf("  (%s/ holds files of a %ld-shard split of this study: torsim status %s --shards %ld)\n",
                  dir.c_str(), n, study.c_str(), n);
  }
  return missing == 0 ? 0 : 3;
}

int cmd_merge(const std::vector<std::string>& args) {
  po::options_description opts("torsim merge FILE... -o OUT");
  std::vector<std::string> inputs;
  std::string out;
  opts.add_options()("help,h", "show this help")("output,o", po::value(&out), "merged study file")(
      "partial", "write the merge even if runs are missing (their status: missing)");
  const po::variables_map vm = parse(args, opts, "input", -1, &inputs);
  if (vm.count("help")) {
    std::cout << opts
              << "\nJoins study files of one study (e.g. the shards of --shard K/N) into one.\n";
    return 0;
  }
  if (inputs.empty() || out.empty()) {
    std::cerr << "torsim merge: give the input study files and -o OUT\n";
    return 2;
  }
  output_target(out);
  std::snprintf(g_partial_file, sizeof g_partial_file, "%s.tmp", out.c_str());
  // Ctrl-C or SIGTERM: stop between inputs; OUT.tmp is removed, OUT untouched
  // (a second signal: at once).
  std::signal(SIGINT, on_run_signal);
  std::signal(SIGTERM, on_run_signal);
  try {
    merge_study_files(inputs, out, vm.count("partial") > 0, &g_run_stop);
  } catch (const Error& e) {
    if (!g_run_stop) throw;
    std::fprintf(stderr, "torsim merge: %s\n", e.what());
    return 128 + g_run_signal;
  }
  std::printf("torsim merge: %zu files -> %s\n", inputs.size(), out.c_str());
  return 0;
}

int cmd_view(const std::vector<std::string>& args) {
  po::options_description opts("torsim view FILE [options]");
  std::string input, size = "1280x720", runs;
  ViewOptions o;
  VideoOptions v;
  opts.add_options()("help,h", "show this help")(
      "output,o", po::value(&o.output), "the page to write (default: FILE with .html)")(
      "run", po::value(&runs),
      "for a study file: the run to show (its run index), or several in one page: K,K,A-B "
      "or all (at most 100; the page picks one with #run=K)")(
      "fps", po::value(&o.fps), "animation frames per simulated second (default 30)")(
      "video", po::value(&v.video),
      "also film the replay into this .mp4 (headless Chromium and ffmpeg; real time)")(
      "frames", po::value(&v.frames_dir), "also keep the filmed frames in this folder (PNG)")(
      "size", po::value(&size), "the filmed window's WIDTHxHEIGHT in pixels (default 1280x720)");
  const po::variables_map vm = parse(args, opts, "file", 1, &input);
  if (vm.count("help")) {
    std::cout << opts
              << "\nWrites one HTML page replaying FILE (a torsim run file, or one run of a "
                 "study file) in 3-D:\nthe fingers, the twisting fingertips, the cube, the "
                 "contact traces, forces and strain,\nwith a time scrubber and plots. It opens "
                 "offline in any browser (three.js is inlined).\nWith --video or --frames the "
                 "page is also filmed, one frame per 1/fps simulated seconds.\n";
    return 0;
  }
  if (input.empty()) {
    std::cerr << "torsim view: a run or study FILE is required (see torsim view --help)\n";
    return 2;
  }
  if (vm.count("size")) {
    const std::size_t x = size.find('x');
    char* end = nullptr;
    const long w = x == std::string::npos ? 0 : std::strtol(size.c_str(), &end, 10);
    const bool ok_w = x != std::string::npos && end == size.c_str() + x;
    const long h = ok_w ? std::strtol(size.c_str() + x + 1, &end, 10) : 0;
    if (!ok_w || *end != '\0' || w <= 0 || h <= 0)
      throw Error("--size must be WIDTHxHEIGHT in pixels (e.g. 1920x1080), got '" + size + "'");
    v.width = static_cast<int>(std::min(w, 100000L));
    v.height = static_cast<int>(std::min(h, 100000L));
  }
  if (!runs.empty()) {
    if (runs == "all") {
      o.all_runs = true;
    } else {
      std::stringstream list(runs);
      for (std::string item; std::getline(list, item, ',');) {
        const std::size_t dash = item.find('-', 1);
        char* end = nullptr;
        const long a = std::strtol(item.c_str(), &end, 10);
        bool ok = !item.empty() && end != item.c_str() && a >= 0;
        long b = a;
        if (ok && dash != std::string::npos && end == item.c_str() + dash) {
          b = std::strtol(item.c_str() + dash + 1, &end, 10);
          ok = b >= a && b - a < 100000;
        }
        if (!ok || *end != '\0')
          throw Error("--run must be a run index K, a list K,K,A-B or all, got '" + runs + "'");
        for (long k = a; k <= b; ++k) o.runs.push_back(k);
      }
      if (o.runs.size() == 1) {
        o.run = o.runs[0];
        o.runs.clear();
      }
    }
  }
  if ((o.all_runs || !o.runs.empty()) && (!v.video.empty() || !v.frames_dir.empty()))
    throw Error("--video and --frames film one run: give --run K");
  o.input = input;
  const ViewReport r = write_view_page(o);
  std::printf("torsim view %s -> %s (%ld frames, %.2f MB, %.3f s)\n", input.c_str(),
              r.output.c_str(), r.frames, static_cast<double>(r.bytes) / 1e6, r.seconds);
  if (!v.video.empty() || !v.frames_dir.empty()) {
    v.page = r.output;
    v.fps = o.fps;
    const VideoReport f = render_video(v);
    std::printf("torsim view: filmed %ld frames at %dx%d, %.3f s at %g frames/s", f.frames,
                v.width, v.height, f.duration, v.fps);
    if (!v.video.empty()) std::printf(" -> %s", v.video.c_str());
    if (!v.frames_dir.empty()) std::printf(" (frames in %s)", v.frames_dir.c_str());
    std::printf(" in %.1f s\n", f.seconds);
  }
  return 0;
}

}  // namespace

/// The command `cmd` with its arguments (after the command's name). Errors
/// are reported here as main() reports its own (cli.hpp).
extern "C" TORSIM_API int torsim_command(const char* cmd, int argc, char** argv) {
  const std::string name = cmd;
  const std::vector<std::string> args(argv, argv + argc);
  return app::guarded(name, [&] {
    if (name == "study") return cmd_study(args);
    if (name == "merge") return cmd_merge(args);
    if (name == "status") return cmd_status(args);
    if (name == "view") return cmd_view(args);
    std::cerr << "torsim: unknown command '" << name << "' (not one of app::kFileCommands)\n";
    return 2;
  });
}

/// `torsim run`'s file: a RunFileStream (torsim_files, HDF5), for
/// run_command.cpp, which has no HDF5 of its own. Throws what it throws.
extern "C" TORSIM_API RunFileSink* torsim_open_run_file(const std::string& path,
                                                        const RunConfig::Output& output,
                                                        const HandParams& hand, std::size_t expected) {
  return new RunFileStream(path, output, hand, expected);
}
