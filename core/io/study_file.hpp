// The study file (schema torsim-study/1), the per-run records it is built
// from, and the crash-safe per-run part files (internal to the core).
//
// A finished run becomes a Record on its worker thread and is saved there as
// a part (a small binary file written to NAME.tmp and renamed, so a part that
// exists is complete); the study's one HDF5 thread writes the record's rows
// straight into the study file as it arrives (no part is read back unless a
// study resumes), and keeps only its per-run numbers and strings.
#pragma once

#include <atomic>

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "run_record.hpp"
#include "torsim/simulation.hpp"

namespace torsim::study_detail {

struct AxisInfo {
  std::string key;
  bool numeric = true;
};

struct StudyInfo {
  std::string text;  ///< the study YAML
  std::string file;
  std::vector<AxisInfo> axes;
  long shard_k = 1, shard_n = 1;
  long total = 0;       ///< runs in this file (a shard's share, or the merged study)
  long study_runs = 0;  ///< runs of the whole study
  bool partial = false;  ///< rows no run wrote are allowed (status missing): a partial merge
  bool single = true;    ///< time series stored as float32
  int compression = 1;   ///< deflate level of the time series (with shuffle), 0: none
  std::string history;   ///< the CF history line
};

/// One run as the study stores it.
struct Record {
  long index = 0;
  std::size_t n_time = 0;                      ///< samples the run computed
  std::vector<RunVariable> vars;               ///< time-dependent (dims[0] = time)
  std::map<std::string, double> numbers;       ///< per-run numbers ("axis:<key>" for numeric axes)
  std::map<std::string, std::string> strings;  ///< status, status_message, config_yaml, plugins,
                                               ///< run_key, "axis:<key>" for text axes
  /// Each time-dependent variable's row of the study file as one finished
  /// HDF5 chunk (filters applied by the worker: shuffle + deflate), so the
  /// writer thread only copies bytes. Empty: the writer converts `vars`.
  std::map<std::string, std::string> chunks;
};

/// The chunk the study file stores for v's row: `time_len` samples (NaN past
/// v's own), float32 if `single`, byte-shuffled and deflated at `level`
/// (the dataset's filter pipeline; level 0: raw).
std::string encode_chunk(const RunVariable& v, std::size_t time_len, bool single, int level);

/// Drift metrics of one run (MODEL.md §7): strain maxima and final values,
/// turns of the torsional joints, strain per revolution, contact-locus radii.
std::map<std::string, double> metrics(const RunResult& r);

/// The record of a finished run: its variables, run_numbers(), metrics and `extra`.
Record make_record(long index, const RunResult& r, std::map<std::string, double> extra,
                   std::map<std::string, std::string> strings);

/// Saves / loads a part (native byte order; Error if damaged).
void write_part(const std::string& path, const Record& r);
Record read_part(const std::string& path);
/// The same in memory: a part's bytes, and a record read from them (`name` in messages).
std::string part_bytes(const Record& r);
Record parse_part(const std::string& bytes, const std::string& name);
/// A worker process's reply: the record (as a part), its chunks, its wall
/// time, whether it came from the run cache, whether its cache entry was damaged.
std::string wire_bytes(const Record& r, double seconds, bool cached, bool cache_damaged);
Record parse_wire(const std::string& bytes, double& seconds, bool& cached,
                  bool& cache_damaged);
/// The run_key of a part ("" if the file is unreadable).
std::string part_key(const std::string& path);

/// Writes a study file row by row. Rows are the runs in index order; add()
/// each once, in any order, then finish(), which renames FILE.tmp to FILE.
/// Destroyed unfinished, it removes FILE.tmp. One thread only (HDF5).
class StudyWriter {
 public:
  StudyWriter(const std::string& output, const StudyInfo& info, std::vector<long> run_indices,
              std::vector<double> time, std::string shard);
  ~StudyWriter();
  StudyWriter(const StudyWriter&) = delete;
  StudyWriter& operator=(const StudyWriter&) = delete;
  void add(std::size_t row, const Record& r);
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

void merge_studies(const std::vector<std::string>& inputs, const std::string& output,
                   bool partial, const std::atomic<bool>* stop = nullptr);
/// The status of every row of a study file ("missing" for rows no run wrote).
std::vector<std::string> file_statuses(const std::string& path);

}  // namespace torsim::study_detail
