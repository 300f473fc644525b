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
#include <optional>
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
  std::string key;       ///< the study's identity (study_key())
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

/// A per-run number a study file records, declared once (units, long name):
/// the study file's variables along `run` get their attributes from here.
struct StudyNumber {
  const char* name;
  const char* units;
  const char* long_name;
  bool per_finger;    ///< recorded as name_1 and name_2
  bool from_metrics;  ///< computed by metrics(); else the study's own record of the run
};
/// The study's own per-run numbers: the drift and friction metrics metrics()
/// computes and the study's record of the run (run_seconds, signal, point,
/// repeat, seed). The run's numbers besides (status_time, integrator
/// statistics, residuals) are run_numbers()'s.
const std::vector<StudyNumber>& study_metrics();
struct NumberInfo {
  std::string units, long_name;
};
/// The units and long name of a per-run number as a study file names it
/// (name_1, name_2 for a per-finger one), from study_metrics() and
/// run_numbers(); empty for a name neither declares.
std::optional<NumberInfo> study_number_info(const std::string& name);
/// The root attributes of torsim-study/1 in file order, declared once.
std::vector<RunAttribute> study_attributes(const StudyInfo& info, const std::string& shard,
                                          const std::string& plugins);
/// docs/file-format.md's tables of a study file: its root attributes and its
/// per-run numbers.
std::string study_numbers_markdown();

/// The drift metrics of one run (study_metrics()): strain maxima and final
/// values, turns of the torsional joints, strain per revolution, contact-locus
/// radii, the friction demand's maxima.
std::map<std::string, double> metrics(const RunResult& r);

/// The record of a finished run: its variables, run_numbers(), metrics and `extra`.
Record make_record(long index, const RunResult& r, std::map<std::string, double> extra,
                   std::map<std::string, std::string> strings);

/// Saves (part_bytes() of a record) / loads a part (native byte order; Error
/// if damaged). A variable
/// with a chunk is saved as its chunk alone (read back into `chunks`, its
/// `data` empty); one without, as its values.
void write_part(const std::string& path, const std::string& part_bytes);
Record read_part(const std::string& path);
/// The same in memory: a part's bytes, and a record read from them (`name` in messages).
std::string part_bytes(const Record& r);
Record parse_part(const std::string& bytes, const std::string& name);
/// A worker process's reply: the record (its part's bytes, chunks
/// included), its wall time, whether it came from the run cache, whether its
/// cache entry was damaged.
std::string wire_bytes(const std::string& part, double seconds, bool cached,
                       bool cache_damaged);
Record parse_wire(const std::string& bytes, double& seconds, bool& cached,
                  bool& cache_damaged);
/// The run_key of a part ("" if the file is unreadable or damaged; Error
/// if it is an earlier torsim's format).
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

/// Which study a study file belongs to (its root attributes): the study's
/// key (study_key()), the shard "K/N", the study file and the build. Throws
/// an Error naming the file when it is no torsim-study/1 file (an HDF5 file
/// of another kind, or not HDF5 at all).
struct StudyIdentity {
  std::string key, shard, file, build;
  std::string yaml;  ///< the study_yaml it was written from
};
StudyIdentity read_identity(const std::string& path);

}  // namespace torsim::study_detail
