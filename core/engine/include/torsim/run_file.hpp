// A run file as the engine sees it: what is written beside the samples
// (RunMetadata), the sink that writes them (RunFileSink), and a file opened
// when it can be and written on a second thread while the run computes
// (DeferredRunFile). torsim_files implements RunFileSink with HDF5
// (RunFileStream, core/io/torsim/run_writer.hpp); `torsim run`
// (core/app/run_command.cpp) opens one through the module
// libtorsim_commands.so, which that thread loads first.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "torsim/export.hpp"
#include "torsim/simulation.hpp"

namespace torsim {

struct LoadedPlugin {
  std::string name, kind, version, file;
};
class Registry;
/// The plugins a run of config c loads, one per kind (plugin_kinds.hpp), with
/// the library file each comes from: what the run file's and the study
/// file's `plugins` attribute record. `own_controller`, if given, names a
/// controller supplied by the caller instead (a Python controller: file "python").
TORSIM_API std::vector<LoadedPlugin> loaded_plugins(const RunConfig& c, const Registry& reg,
                                                    const std::string& own_controller = "");

struct RunMetadata {
  std::string config_yaml;  ///< the fully resolved config
  std::vector<LoadedPlugin> plugins;
  RunConfig::Output output;  ///< variables, precision, compression (unset: all, double, none)
  std::string history;       ///< the CF `history` line (the command that wrote the file)
};

/// A run's file written while the run computes (RunOptions::sink): samples
/// go to PATH.tmp as they come; finish() completes the file and renames it
/// onto PATH; destroyed unfinished, it removes PATH.tmp.
class RunFileSink : public SampleSink {
 public:
  /// Writes the coordinates and attributes, closes and renames PATH.tmp onto
  /// PATH. Throws Error naming the file when a write failed (here or in add()).
  virtual void finish(const RunResult& r, const RunMetadata& meta) = 0;
  /// PATH.tmp, the file being written (removed unless finish() succeeds).
  virtual const std::string& temporary() const = 0;
};

/// A run file opened when it can be and written beside the run: what
/// `torsim run` writes to while libtorsim_commands.so (HDF5 and the ~30
/// libraries under it) loads, and afterwards.
///
/// `load` runs on a thread of its own (the writer), started by the
/// constructor, and returns the opener; the writer then calls the opener and
/// gives the file every sample in order, while the run computes. add()
/// copies each sample into a ring of `hold` samples, in memory reserved once
/// (no allocation per sample); they are handed over `kBatch` at a time. The run waits only when
/// the ring is full (while `load` is still running, or the file is slower
/// than the run). Every call into the file, HDF5's
/// included, comes from one thread at a time: the writer's until file() has
/// returned, the caller's afterwards. The file is the one the opener's sink
/// writes when given every sample itself (DeferredRunFile tests).
///
/// A failure (`load`, the opener or the sink's add() throwing) is kept and
/// rethrown by file(); the samples after it are dropped, so the run is never
/// held up by a file that has failed.
///
/// `temporary` (the file's PATH.tmp) is created at once, so a folder that
/// cannot be written is refused before the run; until the file is opened,
/// destroying this removes it (afterwards the file does, unless finished).
/// Destroyed before file(), the samples not yet written are dropped.
/// While this lives it holds a lock on `temporary` (an open file
/// description lock, fcntl F_OFD_SETLK, apart from HDF5's own flock): a
/// second run writing the same file is refused, and a PATH.tmp that nobody
/// holds is what a killed run left (kill -9, a machine that went down): it is
/// replaced, and replaced_stale() says so.
class TORSIM_API DeferredRunFile final : public SampleSink {
 public:
  using Opener = std::function<std::unique_ptr<RunFileSink>()>;
  /// Samples handed to the writer at once (one wake-up of its thread, which
  /// costs the run more than a sample does where that thread runs on another
  /// CPU: BM_HandOverSample); the ring (16,384 slots in `torsim run`) holds
  /// 8 batches.
  static constexpr std::size_t kBatch = 2048;
  /// Throws Error naming `temporary` when it cannot be created or another
  /// process holds it; `hold` ≥ 1.
  DeferredRunFile(std::string temporary, std::size_t hold, std::function<Opener()> load);
  ~DeferredRunFile() override;  ///< waits for `load`, then for the writer to stop
  DeferredRunFile(const DeferredRunFile&) = delete;
  DeferredRunFile& operator=(const DeferredRunFile&) = delete;

  void add(double t, const Sample& s) override;
  /// The file with every sample so far in it: waits for `load`, the opener
  /// and the writer to take the last sample; later add()s go to the file
  /// directly. Throws what `load`, the opener or the sink threw (the module
  /// missing, the file refused).
  RunFileSink& file();
  const std::string& temporary() const { return temporary_; }
  /// Whether `temporary` was there, unlocked and not empty (a killed run's).
  bool replaced_stale() const { return replaced_stale_; }
  /// After file(): the samples that came before the file was opened, and
  /// the CPU time the writer spent giving the file its samples [ms]. How
  /// long `load` took [ms] (0 until it has returned).
  std::size_t held() const { return held_at_open_; }
  double write_cpu_ms() const { return write_cpu_ms_; }
  double load_ms() const;

 private:
  struct Slot {
    Slot() {}  // user-provided: no zero-fill of the whole Sample before its initializers
    double t = 0;
    Sample s;
  };
  void write();    ///< the writer's loop (on loader_)
  void publish(std::size_t added);  ///< hands the first `added` samples to the writer
  void stop(bool drop);
  /// The slot of the next sample (waiting while the ring is full), or
  /// nullptr after file() or once the file has failed.
  Slot* next_slot();

  std::string temporary_;
  int lock_fd_ = -1;  ///< `temporary`, open and locked while this lives
  bool replaced_stale_ = false;
  std::size_t hold_;
  std::vector<Slot> ring_;  ///< reserved to `hold`, grown one slot at a time, then reused in turn
  Slot* slots_ = nullptr;   ///< ring_.data(): the writer reads through it, never ring_ itself
  /// Samples added: written by the run's thread only, read once by the
  /// writer when the file opens (held_at_open_).
  std::atomic<std::size_t> added_{0};
  std::size_t cursor_ = 0;     ///< added_ % hold_: the next sample's slot (the run's thread only)
  std::size_t handed_ = 0;     ///< added_ when last published (the run's thread only)
  std::size_t room_seen_ = 0;  ///< taken_ when last looked at (the run's thread only)
  std::unique_ptr<RunFileSink> file_;
  std::exception_ptr error_;  ///< written by the writer, read after it has stopped
  // Shared with the writer, under mutex_: samples handed over and taken,
  // whether the run has ended, whether the file has failed.
  std::mutex mutex_;
  std::condition_variable more_, room_;
  std::size_t published_ = 0, taken_ = 0;
  bool closing_ = false, drop_ = false;
  std::atomic<bool> failed_{false};
  std::size_t held_at_open_ = 0;
  double write_cpu_ms_ = 0;
  std::atomic<bool> loaded_{false};
  std::chrono::steady_clock::time_point started_, loaded_at_;
  bool stopped_ = false;  ///< the writer has been joined (the run's thread only)
  std::thread loader_;    ///< last: started when the rest is built
};

/// Where a file given as `path` is written: `path` itself, or the file a
/// symlink at `path` points to (written through; the link stays). Throws
/// Error for a folder, a device node, a pipe or a socket at `path`: those are
/// never replaced (the file is written as TARGET.tmp and renamed onto TARGET).
TORSIM_API std::string output_target(const std::string& path);

}  // namespace torsim
