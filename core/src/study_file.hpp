// The study file (schema torsim-study/1) and the per-run parts it is
// assembled from (internal to the core). All calls on one thread.
#pragma once

#include <map>
#include <string>
#include <vector>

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
  long total = 0;
};

/// Drift metrics of one run (MODEL.md §7): strain maxima and final values,
/// turns of the torsional joints, strain per revolution, contact-locus radii.
std::map<std::string, double> metrics(const RunResult& r);

/// The run_key attribute of a part file ("" if the file is unreadable).
std::string part_key(const std::string& part);

void write_study_from_parts(const std::string& output, const std::vector<std::string>& parts,
                            const StudyInfo& info);
void merge_studies(const std::vector<std::string>& inputs, const std::string& output);

}  // namespace torsim::study_detail
