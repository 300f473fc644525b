#!/usr/bin/env python3
"""torsim view --video / --frames: the replay filmed in headless Chromium and
encoded by Debian's ffmpeg. The video's frame count and duration (from
ffprobe) are the replay's at 30 frames per simulated second, its frames are
the ones kept with --frames, none is blank, the cube moves between them as it
does in the file; bad options and a missing browser or encoder are clear
errors that leave no video behind.

usage: test_video.py TORSIM SOURCE_DIR WORK_DIR
"""
import io
import json
import os
import shutil
import subprocess
import sys

import h5py
import matplotlib.image
import numpy as np

torsim, src, work = sys.argv[1:4]
work = os.path.join(work, "video")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
for tool in ("/usr/bin/chromium", "/usr/bin/ffmpeg", "/usr/bin/ffprobe"):
    if not os.path.exists(tool):
        print(f"{tool} is missing: cmake/install-deps.sh installs it")
        sys.exit(1)
paper = os.path.join(src, "configs", "paper.yaml")


def run(*args, check=True, env=None):
    p = subprocess.run([torsim, *args], capture_output=True, text=True,
                       env=dict(os.environ, **(env or {})))
    if check and p.returncode != 0:
        raise AssertionError(f"torsim {' '.join(args)}: {p.stderr}")
    return p


def probe(path):
    out = subprocess.run(["/usr/bin/ffprobe", "-v", "error", "-count_frames", "-show_entries",
                          "stream=codec_name,width,height,nb_read_frames,duration,pix_fmt",
                          "-of", "json", path], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)["streams"][0]


def image(png_bytes):
    return matplotlib.image.imread(io.BytesIO(png_bytes))[..., :3] * 255


def orange(img):
    """The cube's pixels (its orange, lit or in shade) and their centroid."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    ys, xs = np.nonzero((r > 120) & (r - b > 90) & (g > 0.35 * r) & (g < 0.8 * r))
    return len(xs), np.array([xs.mean(), ys.mean()]) if len(xs) else None


# 1. A 2 s run filmed: 61 frames (t = 0, 1/30, ..., 2), 61/30 s of H.264.
h5 = os.path.join(work, "short.h5")
run("run", paper, "-q", "-o", h5, "--set", "t_end=2")
video, frames = os.path.join(work, "short.mp4"), os.path.join(work, "frames")
p = run("view", h5, "--video", video, "--frames", frames)
print(p.stdout.strip())
s = probe(video)
pngs = sorted(f for f in os.listdir(frames) if f.endswith(".png"))
assert len(pngs) == 61 and int(s["nb_read_frames"]) == 61, (len(pngs), s)
assert abs(float(s["duration"]) - 61 / 30) < 1e-3, s
assert (s["codec_name"], s["width"], s["height"], s["pix_fmt"]) == ("h264", 1280, 720, "yuv420p"), s
assert "filmed 61 frames at 1280x720, 2.033 s at 30 frames/s" in p.stdout, p.stdout
assert not [f for f in os.listdir(work) if ".tmp" in f], os.listdir(work)

# 2. Not blank, and the cube's motion: each kept frame has the page's many
# colours and the cube; the cube moves on screen between t = 0.9 and 2 s
# (the position step at 1 s) and stands still before it.
centres = {}
for k in (0, 27, 45, 60):
    with open(os.path.join(frames, pngs[k]), "rb") as f:
        img = image(f.read())
    colours = len(np.unique(img.reshape(-1, 3).astype(np.uint8), axis=0))
    n, c = orange(img)
    assert colours > 500 and n > 5000, (k, colours, n)
    centres[k] = c
with h5py.File(h5) as f:
    x = f["object_position"][()]
    t = f["time"][()]
moved_file = np.linalg.norm(x[np.searchsorted(t, 2.0)] - x[np.searchsorted(t, 0.9)])
assert moved_file > 5e-3, moved_file
assert np.linalg.norm(centres[27] - centres[0]) < 1.0, centres        # still before the step
assert np.linalg.norm(centres[60] - centres[27]) > 10, centres        # moved after it

# 3. The video holds those frames: frame 45 decoded from the mp4 against the PNG
# (H.264 at crf 20: a mean difference of a few grey levels).
dec = subprocess.run(["/usr/bin/ffmpeg", "-v", "error", "-i", video, "-vf", "select=eq(n\\,45)",
                      "-vframes", "1", "-f", "image2", "-c:v", "png", "-"],
                     capture_output=True, check=True).stdout
with open(os.path.join(frames, pngs[45]), "rb") as f:
    ref = image(f.read())
diff = np.abs(image(dec) - ref).mean()
assert diff < 4, f"frame 45 of the video differs from the filmed frame by {diff:.2f} grey levels"
print(f"video: {s['nb_read_frames']} frames, {float(s['duration']):.3f} s, {s['width']}x{s['height']} "
      f"{s['codec_name']}; the cube moved {np.linalg.norm(centres[60] - centres[27]):.0f} px after "
      f"the step; frame 45 decoded within {diff:.2f} grey levels of the filmed one")

# 4. Frames only, at another size; and a run that lost contact, filmed to its
# last sample.
lost = os.path.join(work, "lost.h5")
assert run("run", paper, "-q", "-o", lost, "--set", "t_end=1", "--set",
           "task.schedule=[{t: 0.2, grasp_force: 0}]", check=False).returncode == 3
only = os.path.join(work, "lost_frames")
p = run("view", lost, "--frames", only, "--size", "640x480")
with h5py.File(lost) as f:
    t_last = float(f["time"][-1])
n = len(os.listdir(only))
assert n == int(np.floor(t_last * 30 + 1e-9)) + 1 + (1 if np.floor(t_last * 30 + 1e-9) / 30 < t_last - 1e-9 else 0), (n, t_last)
with open(os.path.join(only, sorted(os.listdir(only))[-1]), "rb") as f:
    last = image(f.read())
assert last.shape[:2] == (480, 640), last.shape
assert not os.path.exists(os.path.join(work, "lost.mp4"))
print(f"frames only: {n} frames of 640x480 up to the last sample at {t_last:.4f} s")

# 5. Bad input: clear errors, no video written.
def fails(args, words, env=None):
    p = run("view", *args, check=False, env=env)
    assert p.returncode != 0, (args, p.stdout)
    assert words in p.stderr, (args, p.stderr)
    return p.stderr.strip()

msgs = [
    fails([h5, "--video", os.path.join(work, "x.avi")], "give a .mp4 file"),
    fails([h5, "--video", os.path.join(work, "x.mp4"), "--size", "1281x720"], "each even"),
    fails([h5, "--video", os.path.join(work, "x.mp4"), "--size", "big"], "--size must be WIDTHxHEIGHT"),
    fails([h5, "--video", os.path.join(work, "x.mp4")], "needs ffmpeg: /nonexistent/ffmpeg not found",
          env={"TORSIM_FFMPEG": "/nonexistent/ffmpeg"}),
    fails([h5, "--video", os.path.join(work, "x.mp4")], "Chromium (/bin/false)",
          env={"TORSIM_CHROMIUM": "/bin/false"}),
    fails([h5, "--frames", h5], "is a file: give a folder"),
]
assert not [f for f in os.listdir(work) if f.startswith("x.")], os.listdir(work)
print("bad input:\n  " + "\n  ".join(msgs))
