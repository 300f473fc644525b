// The variables of a run file (torsim-run/1), declared once: what the
// table in run_variables.cpp gives the HDF5 writer (run_writer.cpp). Private
// to the engine. (The table and everything derived from it by name, units and
// dims are in torsim::core, which has no HDF5; the writer is in
// torsim_files, loaded only by what writes or reads files.)
#pragma once

#include <array>
#include <string>
#include <vector>

#include "torsim/run_writer.hpp"

namespace torsim::detail {

/// What a sample's variables need besides the sample: its friction demand
/// (derived once per sample and finger, read by five variables) and E(0).
struct Derived {
  std::array<FrictionDemand, kFingers> fd;
  double initial_energy = 0;
};
using Fill = void (*)(const Sample&, const Derived&, double*);

/// One time-dependent variable of torsim-run/1, declared once: name, dims,
/// units, meaning, and how one sample fills its values (row-major over the
/// dims after `time`). run_variables() and RunFileStream both follow it.
struct VariableSpec {
  const char* name;
  std::vector<std::string> dims;
  const char* units;
  const char* long_name;
  Fill fill;
  std::size_t width = 1;  ///< values per sample (derived from dims)
};

/// Every time-dependent variable, in file order.
TORSIM_API const std::vector<VariableSpec>& variable_specs();
/// The friction demand of both fingers at sample `s`.
TORSIM_API void derive(const Sample& s, const HandParams& hand, Derived& d);

}  // namespace torsim::detail
