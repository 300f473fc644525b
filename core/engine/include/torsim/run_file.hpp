// A run file as the engine sees it: what is written beside the samples
// (RunMetadata), the sink that writes them (RunFileSink), and a file opened
// when it can be while the run computes (DeferredRunFile). torsim_files
// implements RunFileSink with HDF5 (RunFileStream, core/io/torsim/run_writer.hpp);
// `torsim run` (core/app/run_command.cpp) opens one through the module
// libtorsim_commands.so, which it loads on a second thread meanwhile.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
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

/// A run file opened when it can be: what `torsim run` writes to while
/// libtorsim_commands.so (HDF5 and the ~30 libraries under it) loads.
///
/// `load` runs on a thread of its own, started by the constructor, and
/// returns the opener; the run computes meanwhile. Until `load` has
/// returned, samples are held (at most `hold`, in memory reserved once: no
/// allocation per sample; at the limit add() waits for `load`). The opener
/// is then called on the run's thread (so every call into the file, HDF5's
/// included, comes from that thread), the held samples go to the file in
/// order and later ones as they come: the file is the one the opener's sink
/// writes when given every sample itself (DeferredRunFile tests).
///
/// `temporary` (the file's PATH.tmp) is created at once, so a folder that
/// cannot be written is refused before the run; until the file is opened,
/// destroying this removes it (afterwards the file does, unless finished).
class TORSIM_API DeferredRunFile final : public SampleSink {
 public:
  using Opener = std::function<std::unique_ptr<RunFileSink>()>;
  /// Throws Error naming `temporary` when it cannot be created.
  DeferredRunFile(std::string temporary, std::size_t hold, std::function<Opener()> load);
  ~DeferredRunFile() override;  ///< waits for `load`
  DeferredRunFile(const DeferredRunFile&) = delete;
  DeferredRunFile& operator=(const DeferredRunFile&) = delete;

  void add(double t, const Sample& s) override;  ///< records a failure to open for file()
  /// The file with every sample so far in it (waits for `load` if need be).
  /// Throws what `load` or the opener threw (the module missing, the file
  /// refused).
  RunFileSink& file();
  const std::string& temporary() const { return temporary_; }
  /// Samples held before the file was opened; how long `load` took [ms].
  std::size_t held() const { return held_.size(); }
  double load_ms() const;

 private:
  void open();

  std::string temporary_;
  std::size_t hold_;
  std::vector<std::pair<double, Sample>> held_;  ///< kept after the file opens (its memory is reserved anyway)
  std::unique_ptr<RunFileSink> file_;
  std::exception_ptr error_;
  Opener opener_;                          ///< set by the loader, read after loaded_ (acquire)
  std::exception_ptr load_error_;          ///< likewise
  std::atomic<bool> loaded_{false};
  std::chrono::steady_clock::time_point started_, loaded_at_;
  std::thread loader_;                     ///< last: started when the rest is built
};

/// Where a file given as `path` is written: `path` itself, or the file a
/// symlink at `path` points to (written through; the link stays). Throws
/// Error for a folder, a device node, a pipe or a socket at `path`: those are
/// never replaced (the file is written as TARGET.tmp and renamed onto TARGET).
TORSIM_API std::string output_target(const std::string& path);

}  // namespace torsim
