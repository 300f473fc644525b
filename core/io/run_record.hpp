// The contents of a run as torsim writes them, without HDF5 (internal): the
// time-dependent variables of torsim-run/1 and the per-run numbers. The run
// file and the study file are both written from these, so they cannot drift.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "torsim/export.hpp"
#include "torsim/run_writer.hpp"
#include "torsim/simulation.hpp"

namespace torsim {

/// One time-dependent variable: dims[0] is "time", data in row-major order.
struct RunVariable {
  std::string name;
  std::vector<std::string> dims;
  std::vector<std::size_t> shape;
  std::string units, long_name;
  std::vector<double> data;
};

/// The variables of torsim-run/1 in file order, from the run's samples.
/// (Exported for the Python module, which builds its Dataset from the same table.)
TORSIM_API std::vector<RunVariable> run_variables(const RunResult& r);

/// The dimensions of torsim-run/1 and torsim-study/1 besides `run`, in file
/// order, declared once: the run file, the study file, merge and the Python
/// Dataset follow this table. `time` has the run's length (size 0 here).
struct Dimension {
  const char* name;
  std::size_t size;                 ///< 0: time
  std::vector<double> values;       ///< numeric coordinates (finger, joint)
  std::vector<const char*> labels;  ///< label coordinates (xyz, quat, dir)
  const char* units;                ///< nullptr for label coordinates
  const char* long_name;
  /// An index (finger, joint): written as int64, not float64.
  bool integer() const { return size != 0 && units != nullptr; }
};
TORSIM_API const std::vector<Dimension>& run_dimensions();
/// The size of dimension `name` in a run of n_time samples.
TORSIM_API std::size_t dimension_size(const std::string& name, std::size_t n_time);

/// The status names by code (status.hpp's table): a study file's CF
/// `flag_values` and `flag_meanings`, and the run file's `status_flags`.
TORSIM_API const std::vector<std::string>& status_names();
/// The code of a status name (failed's for an unknown name; missing's for "").
TORSIM_API int status_code(const std::string& name);

/// docs/file-format.md's generated reference: the dimensions, the variables
/// (name, dims, units, long_name), the root attributes and the status codes,
/// from the tables the files are written from.
TORSIM_API std::string run_file_reference_markdown();

/// One coordinate of torsim-run/1 (an HDF5 dimension scale): numbers or labels.
struct RunCoordinate {
  const char* name;
  std::vector<double> values;       ///< numeric coordinates (time, finger, joint)
  std::vector<const char*> labels;  ///< label coordinates (xyz, quat, dir)
  const char* units;                ///< nullptr for label coordinates
  const char* long_name;
  bool integer = false;             ///< an index (finger, joint): int64
};
/// The coordinates of torsim-run/1 in file order.
TORSIM_API std::vector<RunCoordinate> run_coordinates(const RunResult& r);

/// One root attribute of torsim-run/1: text, a real, or an integer (a count).
struct RunAttribute {
  enum class Type { Text, Real, Integer };
  const char* name;
  Type type = Type::Text;
  std::string text;
  double real = 0;
  long integer = 0;
};
/// The root attributes of torsim-run/1 in file order.
TORSIM_API std::vector<RunAttribute> run_attributes(const RunResult& r, const RunMetadata& meta);
/// One per-run number: a root attribute of torsim-run/1 (an integer there
/// when `count`) and a variable along `run` in torsim-study/1.
struct RunNumber {
  const char* name;
  double value;
  bool count;
  const char* units;
  const char* long_name;
};

/// The run's status time, integrator statistics and residuals, in file order.
TORSIM_API std::vector<RunNumber> run_numbers(const RunResult& r);

}  // namespace torsim
