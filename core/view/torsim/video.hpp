// `torsim view --video FILE.mp4 / --frames DIR`: the replay page rendered
// frame by frame in headless Chromium (Debian's chromium) and encoded with
// Debian's ffmpeg (H.264, yuv420p: plays in browsers, slides and players).
//
// The browser is driven over the Chrome DevTools Protocol on a pipe
// (--remote-debugging-pipe: JSON messages ending in '\0' on its fds 3 and 4),
// with a profile of its own in a temporary folder; it runs in a process group
// of its own, is killed with its parent (PR_SET_PDEATHSIG) and stopped by
// process group when the frames are taken. Frame k shows the replay at
// t_0 + k / fps (the last sample at or before it), up to the run's last
// sample: the video plays in real time at fps frames per second.
#pragma once

#include <string>

#include "torsim/export.hpp"

namespace torsim {

struct VideoOptions {
  std::string page;        ///< the page torsim view wrote
  std::string video;       ///< the .mp4 to write ("" for frames only)
  std::string frames_dir;  ///< where to keep the PNG frames ("" for a temporary folder)
  int width = 1280, height = 720;  ///< the browser's window and the video's size [px]
  double fps = 30;                 ///< frames per simulated second (= per video second)
};

struct VideoReport {
  long frames = 0;
  double duration = 0;  ///< of the video [s]: frames / fps
  double seconds = 0;   ///< wall time to make it
};

/// Renders the frames and encodes the video. Throws Error when Chromium or
/// ffmpeg is missing or fails (with what it printed), when the browser gives
/// the page no WebGL, or when an output cannot be written; a video is
/// written to FILE.tmp.mp4 and renamed, so a failure leaves no partial FILE.
TORSIM_API VideoReport render_video(const VideoOptions& options);

}  // namespace torsim
