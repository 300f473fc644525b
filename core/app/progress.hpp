// How the command line (and the Python module, which prints the same) shows
// a study's progress: a bar on a terminal, else a line every tenth of the
// runs. The engine only reports (StudyOptions::progress).
#pragma once

#include <algorithm>
#include <cstdio>
#include <functional>

#include "torsim/study.hpp"

namespace torsim::app {

/// bar: redraw one line on stderr (a terminal); else plain lines.
inline std::function<void(const StudyProgress&)> study_progress_printer(bool bar) {
  return [bar](const StudyProgress& p) {
    if (bar) {
      const int width = 30;
      const int filled = p.to_run ? static_cast<int>(width * p.finished / p.to_run) : width;
      std::fprintf(stderr, "\r  [%.*s%*s] %ld/%ld runs, %ld failed, ETA %.0f s ", filled,
                   "##############################", width - filled, "", p.done, p.total,
                   p.failed, p.eta_seconds);
      if (p.final) std::fprintf(stderr, "\n");
    } else if (p.final || p.finished % std::max(1L, p.to_run / 10) == 0) {
      std::fprintf(stderr, "study: %ld/%ld runs done, %ld failed, ETA %.0f s\n", p.done, p.total,
                   p.failed, p.eta_seconds);
    }
  };
}

}  // namespace torsim::app
