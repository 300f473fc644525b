// The run cache of `torsim study --cache DIR`: a finished run's record, kept
// under a key of everything that decides it, so that a study that repeats a
// run (an extended axis, a rerun) reuses it instead of computing it again.
//
// The key hashes the torsim build (version and commit), the run's fully
// resolved config (every plugin parameter included), each plugin's name,
// version and a digest of its shared object (a rebuilt plugin is a new
// identity), and the variables the study records. An entry is
// "TSIMCACH" + FNV-1a of the rest + a study part (study_file.hpp), written to a
// unique temporary name and renamed: two array tasks sharing a cache can
// write the same entry at once and a reader never sees half of one. An entry
// that fails any check is removed and recomputed, never trusted.
#pragma once

#include <atomic>
#include <optional>
#include <string>

#include "study_file.hpp"

namespace torsim::study_detail {

/// FNV-1a 128-bit (two 64-bit lanes) of a text, as 32 hex digits.
std::string digest(const std::string& text);
/// The digest of a file's contents (Error if it cannot be read).
std::string file_digest(const std::string& path);

class RunCache {
 public:
  /// Creates DIR if needed; Error if it cannot be written.
  explicit RunCache(std::string dir);
  /// The record under `key`, or nothing (no entry, or a damaged one: removed).
  std::optional<Record> get(const std::string& key) const;
  /// Stores r under `key` (Error if the cache cannot be written).
  void put(const std::string& key, const Record& r) const;
  long damaged() const { return damaged_; }

 private:
  std::string path(const std::string& key) const;
  std::string dir_;
  mutable std::atomic<long> damaged_{0};
};

}  // namespace torsim::study_detail
