// Writes one run to an HDF5 file laid out for xarray/h5netcdf, h5py, pandas
// and MATLAB (schema "torsim-run/1", docs/file-format.md).
//
// Dimensions are HDF5 dimension scales: time, finger (2), joint (3),
// xyz (3), quat (4: w x y z), dir (2: Y Z). Each variable carries `units`
// and `long_name`. The file is written to FILE.tmp and renamed, so a file
// of that name is always complete.
//
// All HDF5 calls must come from one thread (Debian's C++ and hl bindings
// are not thread-safe).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "torsim/export.hpp"
#include "torsim/run_file.hpp"
#include "torsim/simulation.hpp"

namespace torsim {

TORSIM_API void write_run_file(const std::string& path, const RunResult& r,
                               const RunMetadata& meta);

/// The same file written while the run computes (RunOptions::sink): each
/// block of output samples goes to PATH.tmp as it is complete, so the run
/// holds one block (RunFileStream::kBlock samples), not its whole series.
/// The variables are chunked along time, one block per chunk, and sized for
/// the run's output grid; a run that ends early is cut to its samples.
/// finish() writes the coordinates and attributes, closes and renames the
/// file onto PATH; a stream destroyed unfinished (an interrupted run, an
/// error) removes PATH.tmp. The file's contents equal write_run_file's.
class TORSIM_API RunFileStream final : public RunFileSink {
 public:
  static constexpr std::size_t kBlock = 2048;
  /// `expected`: the samples of the output grid (output_sample_count(config)).
  RunFileStream(const std::string& path, const RunConfig::Output& output, const HandParams& hand,
                std::size_t expected);
  ~RunFileStream() override;
  RunFileStream(const RunFileStream&) = delete;
  RunFileStream& operator=(const RunFileStream&) = delete;
  void add(double t, const Sample& s) override;  ///< records an HDF5 failure for finish()
  /// Throws Error naming the file when a write failed (here or in add()).
  void finish(const RunResult& r, const RunMetadata& meta) override;
  /// PATH.tmp, the file being written (removed unless finish() succeeds).
  const std::string& temporary() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The git commit torsim was built from ("unknown" outside a checkout).
TORSIM_API const char* git_commit();

/// CF-style global attributes of torsim's files (Conventions, title, source
/// with the version and commit, references to the paper).
TORSIM_API const char* torsim_version();
TORSIM_API const char* paper_reference();

/// The names of every variable a run file can hold, and the `standard` set
/// (what a study records by default: the hand's motion, the contact, the strain
/// and the energy).
TORSIM_API std::vector<std::string> run_variable_names();
TORSIM_API const std::vector<std::string>& standard_variables();

/// JSON list of the loaded plugins.
TORSIM_API std::string plugins_json(const std::vector<LoadedPlugin>& p);

}  // namespace torsim
