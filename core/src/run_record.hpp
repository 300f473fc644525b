// The contents of a run as torsim writes them, without HDF5 (internal): the
// time-dependent variables of torsim-run/1 and the per-run numbers. The run
// file and the study file are both written from these, so they cannot drift.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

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
std::vector<RunVariable> run_variables(const RunResult& r);
/// One per-run number: a root attribute of torsim-run/1 (an integer there
/// when `count`) and a variable along `run` in torsim-study/1.
struct RunNumber {
  const char* name;
  double value;
  bool count;
};

/// The run's status time, integrator statistics and residuals, in file order.
std::vector<RunNumber> run_numbers(const RunResult& r);

}  // namespace torsim
