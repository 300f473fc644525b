// combine: refine — a boundary found round by round (torsim/study.hpp,
// run_refine_study). The swept box is a lattice of L = (initial − 1) 2^levels
// intervals per axis. Round 0 runs the coarse grid (spacing 2^levels); after
// each round the cells whose corners' classes disagree are halved (2^d
// subcells), and the next round runs the new corners of those subcells. The
// boundary is the set of the finest disagreeing cells, reported by their
// centres with the cell's side as the resolution.
//
// Every round is an ordinary study (combine: zip over the round's points):
// its file OUTPUT.refine/round-R.h5, its workers, containment and limits, its
// runs kept in the run cache OUTPUT.refine/cache (or --cache). OUTPUT is then
// the study of every round's runs in their order, taken from the cache, with
// each run's round and class and the boundary added. A refinement stopped
// (Ctrl-C, a kill) is finished by --resume: the rounds run again from the
// cache, which holds every run that finished.
#include <H5Cpp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>
#include <set>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "h5_util.hpp"
#include "torsim/error.hpp"
#include "torsim/study.hpp"

namespace torsim {
namespace {

namespace fs = std::filesystem;
using Coord = std::vector<long>;

struct Point {
  long round = 0, order = 0;
  int klass = 0;  // 1: the class searched for (a run not ok, or the metric past the threshold)
};

std::string num_text(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

double value_at(const StudyAxis& a, long i, long L) {
  const double t = static_cast<double>(i) / static_cast<double>(L);
  return a.log ? std::exp(std::log(a.lo) + t * (std::log(a.hi) - std::log(a.lo)))
               : a.lo + t * (a.hi - a.lo);
}

/// The classes of a round's runs, in the round's order, from its file.
std::vector<int> classes_of(const std::string& file, const StudySpec::Refine& r, std::size_t n) {
  H5::Exception::dontPrint();
  H5::H5File f(file, H5F_ACC_RDONLY);
  std::vector<signed char> status(n);
  f.openDataSet("status").read(status.data(), H5::PredType::NATIVE_SCHAR);
  std::vector<int> out(n);
  if (r.metric.empty()) {
    for (std::size_t k = 0; k < n; ++k) out[k] = status[k] != 0;  // 0: ok
    return out;
  }
  if (!f.nameExists(r.metric))
    throw Error("refine.classify: the study records no per-run number '" + r.metric +
                "' (docs/file-format.md lists them)");
  const h5::Array a = h5::read_array(f, r.metric);
  if (a.data.size() != n) throw Error("refine.classify: '" + r.metric + "' is not one number per run");
  for (std::size_t k = 0; k < n; ++k)
    out[k] = r.above ? (a.data[k] > r.threshold) : (a.data[k] < r.threshold);  // NaN: 0
  return out;
}

}  // namespace

StudyReport run_refine_study(const StudySpec& spec, const StudyOptions& opt, const Registry& registry) {
  const auto wall0 = std::chrono::steady_clock::now();
  const bool task = opt.refine_round >= 0;  // one shard of one round
  if (opt.shard_n > 1 && !task)
    throw Error(spec.file + ": combine: refine runs round by round, each round needing the "
                "last one's results: run it unsharded, or shard its rounds with --round-command "
                "(studies/slurm-submit.sh does, as Slurm arrays)");
  if (task && opt.cache.empty())
    throw Error("--refine-round needs --cache: the rounds' runs are shared through the run cache");
  if (task && !opt.round_command.empty())
    throw Error("--refine-round runs one round's shard; --round-command drives the rounds: not both");
  if (!opt.round_command.empty() && !opt.sets.empty())
    throw Error("--round-command: the rounds' tasks read the study file only: write the --set "
                "values into it");
  const std::size_t d = spec.axes.size();
  const long L = (spec.refine.initial - 1) << spec.refine.levels;
  const long s0 = 1L << spec.refine.levels;
  // A task replays the rounds before its own in a folder of its own.
  const std::string dir = opt.output + (task ? ".replay" : ".refine");
  std::error_code ec;
  StudyReport total;
  if (task) {
    fs::remove_all(dir, ec);
  } else {
    if (fs::exists(opt.output) && !fs::exists(dir)) {
      if (opt.resume) {  // finished before
        total.finished_before = true;
        return total;
      }
      throw Error(opt.output + " exists: remove it, or --resume a refinement that did not finish");
    }
    if (fs::exists(dir) && !opt.resume)
      throw Error(dir + " exists (an unfinished refinement): finish it with --resume, or remove it");
  }
  fs::create_directories(dir);
  struct Replay {  // a task's replay folder goes, whatever happens
    const std::string& dir;
    bool task;
    ~Replay() {
      std::error_code e;
      if (task) fs::remove_all(dir, e);
    }
  } replay{dir, task};
  const std::string cache = opt.cache.empty() ? dir + "/cache" : opt.cache;

  std::map<Coord, Point> points;
  std::vector<Coord> order;  // every point in the order it was run
  bool task_done = false;    // a task ran its round
  auto run_round = [&](long round, const std::vector<Coord>& todo) {
    const auto r0 = std::chrono::steady_clock::now();
    StudySpec rs = spec;
    rs.combine = "zip";
    rs.repeats = 1;
    rs.text = spec.text + "\n# combine: refine, round " + std::to_string(round) + "\n";
    for (std::size_t a = 0; a < d; ++a) {
      rs.axes[a].values.clear();
      for (const Coord& c : todo) rs.axes[a].values.push_back(num_text(value_at(spec.axes[a], c[a], L)));
      rs.axes[a].numeric = true;
    }
    StudyOptions ro = opt;
    ro.output = dir + "/round-" + std::to_string(round) + ".h5";
    ro.cache = cache;
    ro.resume = false;
    ro.round_command.clear();
    ro.refine_round = -1;
    ro.shard_k = ro.shard_n = 1;
    if (task && round == opt.refine_round) {  // this task's share of its round
      ro.output = opt.output;
      ro.resume = opt.resume;
      ro.shard_k = opt.shard_k;
      ro.shard_n = opt.shard_n;
    } else {
      ro.cache_only = task;  // the rounds before: from the cache, every run
    }
    if (ro.output != opt.output) {  // the refinement's own round file (a task's is the user's)
      fs::remove(ro.output, ec);
      fs::remove_all(ro.output + ".parts", ec);
    }
    if (!opt.round_command.empty()) {
      // The round computed elsewhere: its command, then its runs from the cache.
      const std::string cmd = opt.round_command + " " + std::to_string(round);
      setenv("TORSIM_REFINE_ROUND", std::to_string(round).c_str(), 1);
      setenv("TORSIM_REFINE_CACHE", fs::absolute(cache).string().c_str(), 1);
      std::fflush(nullptr);
      const int st = std::system(cmd.c_str());
      if (opt.stop && opt.stop->load()) {
        total.interrupted = true;
        total.signal = opt.stop_signal ? opt.stop_signal->load() : 0;
        return false;
      }
      if (st != 0)
        throw Error("combine: refine: round " + std::to_string(round) + "'s command (" + cmd +
                    ") " +
                    (st < 0 || !WIFEXITED(st) ? std::string("did not finish")
                                              : "exited with " + std::to_string(WEXITSTATUS(st))) +
                    "; the runs it finished are in the cache " + cache + ": --resume goes on");
    }
    StudyReport rep;
    try {
      rep = run_study(rs, ro, registry);
    } catch (const Error& e) {
      if (!ro.cache_only) throw;
      throw Error("--refine-round " + std::to_string(opt.refine_round) + ": round " +
                  std::to_string(round) + " is not all in the cache (its shards first): " +
                  e.what());
    }
    total.run += rep.run;
    total.cached += rep.cached;
    total.failed += rep.failed;
    total.crashed += rep.crashed;
    total.timed_out += rep.timed_out;
    total.out_of_memory += rep.out_of_memory;
    total.run_seconds += rep.run_seconds;
    total.hdf5_seconds += rep.hdf5_seconds;
    if (!opt.round_command.empty()) total.computed_here += rep.run - rep.cached;
    if (ro.output == opt.output) {  // a task: its shard is its file
      total.total = rep.total;
      total.skipped = rep.skipped;
      total.interrupted = rep.interrupted;
      total.signal = rep.signal;
      task_done = true;
      return false;
    }
    if (rep.interrupted) {
      total.interrupted = true;
      total.signal = rep.signal;
      return false;
    }
    const std::vector<int> k = classes_of(ro.output, spec.refine, todo.size());
    for (std::size_t i = 0; i < todo.size(); ++i) {
      points[todo[i]] = Point{round, static_cast<long>(order.size()), k[i]};
      order.push_back(todo[i]);
    }
    fs::remove(ro.output, ec);
    RefineRound rr;
    rr.runs = static_cast<long>(todo.size());
    rr.cached = rep.cached;
    rr.run_seconds = rep.run_seconds;
    rr.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    total.rounds.push_back(rr);
    return true;
  };
  // The corners of the cell with min corner c and side s.
  auto corners = [&](const Coord& c, long s) {
    std::vector<Coord> out;
    for (unsigned m = 0; m < (1u << d); ++m) {
      Coord p = c;
      for (std::size_t a = 0; a < d; ++a)
        if (m & (1u << a)) p[a] += s;
      out.push_back(p);
    }
    return out;
  };
  auto disagrees = [&](const Coord& c, long s) {
    const std::vector<Coord> k = corners(c, s);
    const int first = points.at(k[0]).klass;
    return std::any_of(k.begin() + 1, k.end(), [&](const Coord& p) { return points.at(p).klass != first; });
  };

  // Round 0: the coarse grid, and its cells.
  std::vector<Coord> todo, active;
  {
    const long n = spec.refine.initial;
    long count = 1;
    for (std::size_t a = 0; a < d; ++a) count *= n;
    for (long k = 0; k < count; ++k) {  // the first axis slowest, as a grid
      Coord c(d, 0);
      bool cell = true;
      long rest = k;
      for (std::size_t a = d; a-- > 0;) {
        const long digit = rest % n;
        rest /= n;
        c[a] = digit * s0;
        cell = cell && digit < n - 1;
      }
      todo.push_back(c);
      if (cell) active.push_back(c);
    }
  }
  long side = s0, rounds = 1;
  bool stopped = !run_round(0, todo);
  long last_run = 0;  // the last round that ran runs
  for (long r = 1; !stopped && r <= spec.refine.levels; ++r) {
    std::vector<Coord> next;
    const long half = side / 2;
    for (const Coord& c : active) {
      if (!disagrees(c, side)) continue;
      for (const Coord& sub : corners(c, half)) next.push_back(sub);
    }
    if (next.empty()) break;
    std::set<Coord> seen;
    for (const Coord& c : next)
      for (const Coord& p : corners(c, half))
        if (!points.count(p)) seen.insert(p);
    const std::vector<Coord> fresh(seen.begin(), seen.end());
    active = std::move(next);
    side = half;
    ++rounds;
    if (!fresh.empty()) {
      last_run = r;
      stopped = !run_round(r, fresh);
    } else {
      total.rounds.push_back(RefineRound{});  // a round of no new points: `round` k is round k
    }
  }
  if (task) {
    if (!task_done)
      throw Error("--refine-round " + std::to_string(opt.refine_round) + ": the refinement " +
                  (opt.refine_round > last_run
                       ? "runs its last runs in round " + std::to_string(last_run)
                       : "runs no new runs in round " + std::to_string(opt.refine_round)));
    total.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return total;
  }
  if (stopped) {  // the cache keeps what finished: --resume goes on from it
    total.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return total;
  }

  // OUTPUT: every round's runs, in order, from the cache.
  StudySpec us = spec;
  us.combine = "zip";
  us.repeats = 1;
  us.text = spec.text + "\n# combine: refine: the rounds' runs\n";
  for (std::size_t a = 0; a < d; ++a) {
    us.axes[a].values.clear();
    for (const Coord& c : order) us.axes[a].values.push_back(num_text(value_at(spec.axes[a], c[a], L)));
    us.axes[a].numeric = true;
  }
  StudyOptions uo = opt;
  uo.cache = cache;
  uo.resume = false;
  fs::remove_all(opt.output + ".parts", ec);
  const StudyReport rep = run_study(us, uo, registry);
  total.total = rep.total;
  total.skipped = rep.skipped;
  if (rep.interrupted) {
    total.interrupted = true;
    total.signal = rep.signal;
    return total;
  }
  {
    H5::Exception::dontPrint();
    H5::H5File f(opt.output, H5F_ACC_RDWR);
    h5::Array round, klass;
    round.dims = klass.dims = {"run"};
    round.shape = klass.shape = {order.size()};
    for (const Coord& c : order) {
      round.data.push_back(static_cast<double>(points.at(c).round));
      klass.data.push_back(static_cast<double>(points.at(c).klass));
    }
    round.units = klass.units = "1";
    round.long_name = "combine: refine: the round that ran the run (0: the coarse grid)";
    klass.long_name = "combine: refine: the run's class (1: " + spec.refine.classify + ")";
    h5::write_variable(f, "refine_round", round, false);
    h5::write_variable(f, "refine_class", klass, false);
    std::vector<Coord> cells;
    for (const Coord& c : active)
      if (disagrees(c, side)) cells.push_back(c);
    std::vector<double> idx, axis_idx;
    for (std::size_t k = 0; k < cells.size(); ++k) idx.push_back(static_cast<double>(k));
    for (std::size_t a = 0; a < d; ++a) axis_idx.push_back(static_cast<double>(a));
    h5::write_scale(f, "boundary", idx, "1", "a cell of the boundary (the finest disagreeing cells)", true);
    h5::write_scale(f, "axis", axis_idx, "1", "the swept axis (the order of the study's axes)", true);
    h5::Array b, lo, hi, res;
    b.dims = {"boundary", "axis"};
    b.shape = {cells.size(), d};
    lo.dims = hi.dims = res.dims = {"axis"};
    lo.shape = hi.shape = res.shape = {d};
    for (const Coord& c : cells)
      for (std::size_t a = 0; a < d; ++a)
        b.data.push_back(value_at(spec.axes[a], 2 * c[a] + side, 2 * L));  // the cell's centre
    std::string keys;
    for (std::size_t a = 0; a < d; ++a) {
      const StudyAxis& ax = spec.axes[a];
      res.data.push_back(ax.log ? value_at(ax, side, L) / ax.lo : value_at(ax, side, L) - ax.lo);
      keys += (a ? "\n" : "") + ax.key;
    }
    b.long_name = "the boundary: the centres of the finest cells whose corners' classes disagree";
    res.long_name = "the boundary's resolution: the finest cells' side (a factor on a log axis)";
    // Each round: its runs, its wall time and the runs' own (its overhead beside them).
    std::vector<double> ridx;
    h5::Array rruns, rwall, rrun;
    rruns.dims = rwall.dims = rrun.dims = {"round"};
    rruns.shape = rwall.shape = rrun.shape = {total.rounds.size()};
    for (std::size_t k = 0; k < total.rounds.size(); ++k) {
      ridx.push_back(static_cast<double>(k));
      rruns.data.push_back(static_cast<double>(total.rounds[k].runs));
      rwall.data.push_back(total.rounds[k].wall_seconds);
      rrun.data.push_back(total.rounds[k].run_seconds);
    }
    h5::write_scale(f, "round", ridx, "1", "a round of the refinement (0: the coarse grid)", true);
    rruns.units = "1";
    rwall.units = rrun.units = "s";
    rruns.long_name = "the round's runs (new points)";
    rwall.long_name = "the round's wall time (its runs, the workers, the file, classifying)";
    rrun.long_name = "the sum of the round's runs' wall times (0 for runs from the cache)";
    h5::write_variable(f, "round_runs", rruns, false);
    h5::write_variable(f, "round_wall_seconds", rwall, false);
    h5::write_variable(f, "round_run_seconds", rrun, false);
    h5::write_variable(f, "boundary_point", b, false);
    h5::write_variable(f, "refine_resolution", res, false);
    H5::Group root = f.openGroup("/");
    h5::write_string_attr(root, "refine_classify", spec.refine.classify);
    h5::write_string_attr(root, "refine_axes", keys);
    h5::write_integer_attr(root, "refine_initial", spec.refine.initial);
    h5::write_integer_attr(root, "refine_levels", spec.refine.levels);
    h5::write_integer_attr(root, "refine_rounds", rounds);
    h5::write_integer_attr(root, "refine_grid_runs",
                           static_cast<long long>(std::pow(static_cast<double>(L + 1), static_cast<double>(d))));
  }
  fs::remove_all(dir, ec);  // the rounds' files and (when it was ours) the cache
  total.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return total;
}

}  // namespace torsim
