// Parameter studies: a YAML spec names a base config and the key paths to
// sweep; `run_study` runs every point on a pool of workers and writes one
// HDF5 file (schema "torsim-study/1", docs/file-format.md). The spec's keys
// are declared once (study.cpp's table): docs/study.md, generated from it,
// is their reference (installed with the docs).
//
//   base: ../configs/paper-ramps.yaml        # relative to the study file
//   set: {t_end: 1.0}                        # fixed overrides (optional)
//   axes:
//     - {key: contact.torsion.params.k_omega, logspace: [1, 3, 3]}   # 10, 100, 1000
//     - {key: scenario.approach_angle, values: [[0.47, 0.47], [0.35, 0.6]]}
//   combine: grid          # grid (all combinations) | zip (element-wise) | sample
//
// Every run is the base config with `set`, then the point's axis values, then
// `seed` = a seed derived from the study seed and the run index (so a run's
// result does not depend on which worker ran it or in which order).
//
// Crash safety: each finished run is saved by its worker to
// FILE.parts/run-NNNNNNN.part (temporary name, then rename; no HDF5), and its
// rows are written into FILE.tmp by the calling thread, which makes every
// HDF5 call; FILE.tmp becomes FILE when the last run is in. `--resume`
// rewrites the rows of the runs whose part exists and runs the others.
#pragma once

#include <atomic>
#include <functional>

#include <cstdint>
#include <string>
#include <vector>

#include "torsim/config.hpp"
#include "torsim/export.hpp"

namespace torsim {

class Registry;

struct StudyAxis {
  std::string key;
  std::vector<std::string> values;  ///< YAML text of each value (grid/zip)
  bool numeric = true;              ///< every value is a number
  double lo = 0, hi = 0;            ///< range (sample)
  bool log = false;                 ///< sample in log space
};

/// The least memory a run gets by default [MB]: the default per-run limit is
/// what the process may use (cgroup, RLIMIT_AS, RAM) over the workers started;
/// a share below this is an error (the worker could not load its plugins).
inline constexpr double kMinRunMemoryMb = 256;
/// What a study holds per run of its shard before any runs [bytes]: the
/// parsed config, its overrides and the row's bookkeeping (measured: 20 KiB;
/// 90,000 runs peak at 1.85 GB). A shard that would need more than half the
/// memory the process may use is refused before it is expanded into configs.
inline constexpr double kStudyBytesPerRun = 24 * 1024;
/// The most worker processes (or threads) a study starts (--jobs).
inline constexpr int kMaxJobs = 4096;
/// The most runs one study may have (counted before it is expanded).
inline constexpr double kMaxStudyRuns = 1e6;

struct StudySpec {
  std::string file;           ///< the study file
  std::string base;           ///< the base config (resolved path)
  std::vector<Override> set;  ///< fixed overrides
  std::vector<StudyAxis> axes;
  std::string combine = "grid";
  long samples = 0;
  std::string sampling = "latin-hypercube";
  long repeats = 1;
  std::uint64_t seed = 1;
  /// Per-run limits (`limits:`), enforced on the worker processes: a run past
  /// them is recorded as `timeout` / `out_of_memory` and the study goes on.
  double run_seconds = 3600;  ///< limits.run_seconds [s], 0: none
  double run_memory_mb = 0;   ///< limits.run_memory_mb [MB] of address space, 0: RAM / jobs
  std::string text;  ///< the study YAML as given
  /// combine: refine (`refine:`): what a run's class is, the coarse grid's
  /// points per axis and the rounds of refinement.
  struct Refine {
    std::string classify = "status";  ///< "status" (a run not ok) or "METRIC > X" / "METRIC < X"
    std::string metric;               ///< the metric of "METRIC op X" ("" for status)
    bool above = true;                ///< op: > (true) or < (false)
    double threshold = 0;
    long initial = 5;  ///< points per axis of round 0's grid
    long levels = 3;   ///< rounds after it; each halves the spacing
  } refine;
};

struct StudyRun {
  long index = 0;  ///< global run index
  long point = 0, repeat = 0;
  /// combine: sobol: the run's Saltelli matrix (0 A, 1 B, 2 + i AB_i) and row.
  long sobol_matrix = -1, sobol_row = -1;
  std::vector<std::string> values;  ///< one per axis (YAML text)
  std::uint64_t seed = 0;
  std::vector<Override> overrides;  ///< set + axis values + seed
};

TORSIM_API StudySpec load_study(const std::string& file);

/// A study given as `text` (Python's torsim.study with YAML text or a dict),
/// named `file` in messages, a relative base: taken from `folder`.
TORSIM_API StudySpec load_study_text(const std::string& text, const std::string& file,
                                     const std::string& folder);
/// The plugin folders a study's runs may use: its base's plugin_path as the
/// study's set: and `sets` (torsim study --set) leave it, and every value an
/// axis on plugin_path gives it (the union, in that order, each once).
TORSIM_API std::vector<std::string> study_plugin_path(const StudySpec& spec,
                                                      const std::vector<Override>& sets);
/// docs/study.md's reference: every key of a study spec (type, unit, default,
/// an example, meaning), from the table load_study() reads them by.
TORSIM_API std::string study_reference_markdown();
/// Each declared key's example: `section` "" (top level), "limits" or
/// "axes[]", its value as YAML, and the top-level lines it needs besides.
struct StudyKeyExample {
  std::string section, key, value, needs;
};
TORSIM_API std::vector<StudyKeyExample> study_key_examples();
/// Every run of the study, in index order; with `shard_n` > 1, only those of
/// shard `shard_k` (index % shard_n == shard_k − 1): a shard of a large study
/// never holds the others' runs.
TORSIM_API std::vector<StudyRun> expand_study(const StudySpec& spec, long shard_k = 1,
                                              long shard_n = 1);
/// The runs a study expands to, counted without expanding it (combine:
/// refine: at most, its finest grid).
TORSIM_API double run_count(const StudySpec& spec);
/// The seed of run `index` of a study with seed `seed` (splitmix64).
TORSIM_API std::uint64_t derive_seed(std::uint64_t seed, long index);

/// Where a study stands, after each finished run (StudyOptions::progress).
struct StudyProgress {
  long finished = 0;  ///< runs finished in this call
  long to_run = 0;    ///< runs this call runs (the study's minus those done before)
  long done = 0;      ///< runs done, including those of an earlier, resumed attempt
  long total = 0;     ///< the runs of this shard
  long failed = 0;    ///< of done: not ok (failed, crashed, timeout, out of memory)
  double eta_seconds = 0;
  bool final = false;  ///< the last call, when the study returns
};

struct StudyOptions {
  std::string output;  ///< the study file
  int jobs = 0;        ///< workers (0: all cores)
  bool resume = false;
  long shard_k = 1, shard_n = 1;  ///< run the runs with index % n == k − 1
  /// Called on the calling thread after each finished run and once at the
  /// end (final): how the front end shows it is its own (core/app/progress.hpp).
  std::function<void(const StudyProgress&)> progress;
  /// `--set key=value` for every run, applied after the study's own `set:` (an axis
  /// key may not be set); recorded in the study file's study_yaml.
  std::vector<Override> sets;
  std::string history;  ///< the CF history line of the file (the command)
  /// A run cache folder (--cache DIR, run_cache.hpp): runs whose resolved
  /// config, plugin identities and torsim build match an entry are reused.
  std::string cache;
  /// Where runs execute. Process (the default): forked worker processes, so a
  /// plugin's crash, hang or memory blow-up costs its run only (recorded as
  /// crashed / timeout / out_of_memory). Thread: worker threads, no
  /// containment and no limits (a crash ends the study).
  enum class Isolation { Process, Thread } isolation = Isolation::Process;
  double run_timeout = -1;    ///< overrides limits.run_seconds if ≥ 0
  double run_memory_mb = -1;  ///< overrides limits.run_memory_mb if ≥ 0
  /// With resume: runs recorded as failed, crashed, timeout or out_of_memory run again.
  bool retry_failed = false;
  /// Polled between runs: when it reads true the study stops after the runs
  /// in progress and keeps what is done (the front end sets it, e.g. from a
  /// SIGINT/SIGTERM handler: core/app/signals.hpp). `stop_signal`, if set,
  /// says which signal it was (StudyReport::signal).
  std::atomic<bool>* stop = nullptr;
  const std::atomic<int>* stop_signal = nullptr;
  /// Once set (a second SIGINT/SIGTERM), the runs in flight are given up —
  /// their workers killed, whatever a plugin is doing — and the study stops
  /// within ~0.2 s, keeping what is done (worker processes only: a thread
  /// cannot be stopped from outside).
  const std::atomic<bool>* abandon = nullptr;
  /// A run the cache does not hold is an error naming it, not computed (a
  /// refinement's task replaying the rounds before its own).
  bool cache_only = false;
  /// combine: refine, its rounds computed elsewhere (e.g. as Slurm arrays):
  /// before each round R this shell command runs with R appended (and
  /// TORSIM_REFINE_ROUND, TORSIM_REFINE_CACHE in its environment); it must put
  /// round R's runs into the cache (`--refine-round R --shard K/N --cache`
  /// tasks); the round is then taken from the cache, a run it lacks computed
  /// here (and counted: StudyReport::computed_here).
  std::string round_command;
  /// combine: refine, one task of a sharded round: with shard K/N and a cache,
  /// replay rounds 0 … R−1 from the cache (cache_only) and run shard K/N of
  /// round R's runs into `output` (an ordinary study file of those runs). −1: not a task.
  long refine_round = -1;
};

/// One round of a refinement: its runs, its wall time and the runs' own.
struct RefineRound {
  long runs = 0, cached = 0;
  double wall_seconds = 0, run_seconds = 0;
};

struct StudyReport {
  /// total runs of this file; run now; skipped (resumed from parts); failed:
  /// the file's runs that are not ok, resumed ones included
  long total = 0, run = 0, skipped = 0, failed = 0;
  long crashed = 0, timed_out = 0, out_of_memory = 0;  ///< of `failed`: contained faults
  long retried = 0;         ///< of `run`, failed runs of an earlier attempt run again
  long cached = 0;          ///< of `run`, taken from the run cache
  long cache_damaged = 0;   ///< cache entries found damaged (recomputed)
  bool interrupted = false;
  bool finished_before = false;  ///< --resume of a study whose file is complete: nothing run
  int signal = 0;  ///< the signal that interrupted it (SIGINT, SIGTERM), 0 if none
  double wall_seconds = 0;
  double hdf5_seconds = 0;  ///< CPU time of the writer thread in HDF5 (parts + study file)
  double run_seconds = 0;   ///< sum of the runs' wall times
  /// combine: refine: each round (its overhead: wall − run_seconds / workers)
  std::vector<RefineRound> rounds;
  long computed_here = 0;  ///< with round_command: runs the rounds' commands left out of the cache
};

/// Runs (or resumes) a study. Throws ConfigError for a bad spec or a run
/// config that does not load; a run that fails is recorded and the study goes on.
TORSIM_API StudyReport run_study(const StudySpec& spec, const StudyOptions& options,
                                 const Registry& registry);
/// combine: refine (refine.cpp; expand_study gives its round 0): round 0 the coarse grid, each later round
/// the cells whose corners' classes disagree, halved; every round an
/// ordinary study (its own file in OUTPUT.refine/, the runs cached there),
/// then OUTPUT: the union of the rounds' runs (from the cache) with each
/// run's round and class and the boundary (the finest disagreeing cells'
/// centres) and its resolution.
TORSIM_API StudyReport run_refine_study(const StudySpec& spec, const StudyOptions& options,
                                        const Registry& registry);

/// The state on disk of one shard of a study (torsim status).
struct ShardState {
  long k = 1, n = 1;
  std::string file;        ///< its study file (NAME-shardKofN.h5, or NAME.h5 for N = 1)
  long runs = 0;           ///< runs of the study in this shard
  long ok = 0, not_ok = 0, failed = 0;  ///< done: status ok; contact_lost/diverged; failed
  bool finished = false;   ///< the file is complete
  bool in_progress = false;  ///< FILE.parts holds finished runs of an interrupted attempt
  /// Set when the shard's file or parts belong to another study (another
  /// study_key or shard): which, and why; its runs then count as missing.
  std::string other_study;
  long missing() const { return runs - ok - not_ok - failed; }
};
/// Reads the shard files and their parts under `dir` (names as torsim study
/// and studies/slurm-submit.sh give them), checking that each belongs to
/// this study run with `sets` (its study_key, as `torsim study` records it).
/// Throws Error for a damaged file.
TORSIM_API std::vector<ShardState> study_state(const StudySpec& spec, const std::string& dir,
                                               long shards, const std::vector<Override>& sets = {});

/// Joins study files (e.g. shards) into one, runs in index order. Refuses
/// inputs of different studies or torsim builds, a run present twice, and,
/// unless `partial`, a set that misses runs (naming them and their shards);
/// with `partial` the missing runs are rows of status `missing`.
TORSIM_API void merge_study_files(const std::vector<std::string>& inputs,
                                  const std::string& output, bool partial = false,
                                  const std::atomic<bool>* stop = nullptr);

}  // namespace torsim
