// `torsim view`: a self-contained HTML replay of a run (three.js inlined).
//
// Reads a torsim-run/1 file, or one run of a torsim-study/1 file, and writes
// one HTML page that opens offline in any browser: the fingers at their
// recorded joint angles (links from the run's own config), the hemispherical
// fingertips twisting with q_i3, the cube and its frame, the contact points
// and their traces on the faces, the grasp-force vectors and strain gauges,
// a time scrubber with play/pause and speed, an orbiting camera, and small
// plots (f_i, K_omega_i, friction utilization, the object's error) with a
// cursor. A run that stopped early shows where and why.
//
// The animation frames are the samples nearest to k / fps; the plots keep
// kViewPlotBuckets buckets of samples, each its first sample and the samples
// of every plotted series' minimum and maximum (a spike keeps its height). three.js is Debian's libjs-three,
// read from kThreeDir (or $TORSIM_THREE_DIR) when the page is written.
#pragma once

#include <string>
#include <vector>

#include "torsim/export.hpp"

namespace torsim {

inline constexpr int kViewPlotBuckets = 600;
inline constexpr int kViewMaxRuns = 100;  ///< runs of a study in one page

struct ViewOptions {
  std::string input;   ///< a run file or a study file
  std::string output;  ///< the page (default: the input with .html)
  long run = -1;       ///< for a study file: the run index (its `run` coordinate)
  std::vector<long> runs;  ///< several runs of a study in one page (then `run` is unused)
  bool all_runs = false;   ///< every run of the study (at most kViewMaxRuns)
  double fps = 30;     ///< animation frames per simulated second
};

struct ViewReport {
  std::string output;
  long frames = 0;
  std::uintmax_t bytes = 0;  ///< size of the page
  double seconds = 0;        ///< time to write it
};

/// Writes the page. Throws Error for a file that is not a torsim file, one
/// that lacks the variables the scene needs (q, object_position,
/// object_quaternion), a run index out of range, or an output that cannot
/// be written.
TORSIM_API ViewReport write_view_page(const ViewOptions& options);

}  // namespace torsim
