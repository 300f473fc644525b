#!/usr/bin/env python3
"""torsim view: the page of a run renders in headless Chromium (Debian's
chromium, started and stopped by this test) without a JavaScript error, shows
the cube where the file says it is, and plays in real time; a study run (with
its swept values) and a run that lost contact render too; the plots have
ticks, a legend, one unit each and a range one spike cannot squash; nothing
moves between frames; the layout follows the window; the camera can be set
from the URL; without WebGL the page says so and keeps its plots; bad input
gets clear errors.

usage: test_view.py TORSIM SOURCE_DIR WORK_DIR
"""
import io
import os
import shutil
import subprocess
import sys

import h5py
import matplotlib.image
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cdp import CHROMIUM, Browser  # noqa: E402

torsim, src, work = sys.argv[1:4]
work = os.path.join(work, "view")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
if not os.path.exists(CHROMIUM):
    print("chromium is missing: cmake/install-deps.sh installs it")
    sys.exit(1)
paper = os.path.join(src, "configs", "paper.yaml")


def run(*args, check=True):
    p = subprocess.run([torsim, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"torsim {' '.join(args)}: {p.stderr}")
    return p


def view(*args):
    p = run("view", *args)
    # "torsim view IN -> OUT (N frames, X MB, S s)"
    frames, mb, seconds = p.stdout.split("(")[1].rstrip(")\n").split(", ")
    return int(frames.split()[0]), float(mb.split()[0]), float(seconds.split()[0])


def cube_pixels(png, rect):
    """The cube's pixels (its orange, lit or in shade) in the scene's
    rectangle [left, top, width, height] of the page, and their centroid in
    page pixels."""
    x0, y0, w, h = (int(round(v)) for v in rect)
    img = matplotlib.image.imread(io.BytesIO(png))[y0:y0 + h, x0:x0 + w, :3] * 255
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    mask = (r > 120) & (r - b > 90) & (g > 0.35 * r) & (g < 0.8 * r)
    ys, xs = np.nonzero(mask)
    return img, len(xs), (np.array([xs.mean() + x0, ys.mean() + y0]) if len(xs) else None)


def check_page(page, times, expect_status, fragment=""):
    """Renders `page` at `times`; returns the probes, after checking each frame."""
    probes = []
    with Browser() as b:
        b.open("file://" + page + fragment)
        for t in times:
            p = b.evaluate(f"torsimView.seek({t})")
            img, n, centre = cube_pixels(b.screenshot(), p["scene_rect"])
            assert p["errors"] == [] and b.console_errors() == [], (p["errors"], b.console_errors())
            assert p["status"] == expect_status, p
            # not blank: many colours, and the cube is drawn where the page projects it
            colours = len(np.unique(img.reshape(-1, 3).astype(np.uint8), axis=0))
            assert colours > 200, f"a nearly blank frame at t = {t} ({colours} colours)"
            size = p["cube_px_size"]
            assert n > 0.3 * size * size, (t, n, size)
            off = np.linalg.norm(centre - np.array(p["cube_px"]))
            assert off < 0.2 * size, f"cube drawn {off:.1f} px from its projected centre at t = {t}"
            p["drawn_px"] = centre.tolist()
            probes.append(p)
    return probes


# 1. The paper run: two times, the cube's motion as recorded.
h5 = os.path.join(work, "paper.h5")
run("run", paper, "-q", "-o", h5)
page = os.path.join(work, "paper.html")
frames, mb, seconds = view(h5, "-o", page)
assert frames == 301, frames          # 10 s at 30 frames per second, and t = 0
assert mb < 3, f"the page of a 10 s run is {mb} MB"
assert seconds < 1, f"writing the page took {seconds} s"
size_mb = os.path.getsize(page) / 1e6
a, b = check_page(page, [0.5, 9.5], "ok")
with h5py.File(h5) as f:
    t, x = f["time"][()], f["object_position"][()]
    for p in (a, b):
        k = int(np.argmin(np.abs(t - p["t"])))
        assert np.allclose(p["object_position"], x[k], rtol=1e-5, atol=1e-9), (p, x[k])
moved_drawn = np.array(b["drawn_px"]) - np.array(a["drawn_px"])
moved_projected = np.array(b["cube_px"]) - np.array(a["cube_px"])
assert np.linalg.norm(moved_projected) > 10, moved_projected   # the cube does move on screen
err = np.linalg.norm(moved_drawn - moved_projected)
assert err < 0.15 * np.linalg.norm(moved_projected) + 2, (moved_drawn, moved_projected)
print(f"paper run: {frames} frames, {size_mb:.2f} MB, written in {seconds * 1e3:.0f} ms; the cube "
      f"moved {np.linalg.norm(moved_drawn):.1f} px on screen, {err:.1f} px from its recorded motion")

# 2. Playing: real time, each frame drawn in well under its 1/30 s.
with Browser() as br:
    br.open("file://" + page)
    bench = br.evaluate("torsimView.bench(150)")
    play = br.evaluate("torsimView.play(3)")
    assert br.console_errors() == [], br.console_errors()
assert bench["median_ms"] < 1000 / 30 / 2, bench
# 1 simulated s per wall s over the span the player's clock ran (its first to
# its last animation callback), to 1 % of it. The browser's own delays are
# bounded apart: its first callback, and the timer after the last, each
# within 0.5 s (under a loaded CI the first has come 0.1 s late: over the
# 2 frames once allowed for it).
assert play["first_tick"] is not None and play["first_tick"] < 0.5, play
assert play["wall"] - play["last_tick"] < 0.5, play
ran = play["last_tick"] - play["first_tick"]
assert abs(play["simulated"] - ran) < 0.01 * ran, play
# each animation callback of the browser shows the next frame (none dropped by drawing)
assert play["shown"] >= 0.7 * min(30, play["display_fps"]) * play["wall"], play
print(f"playing: frame drawn in {bench['median_ms']:.2f} ms median ({bench['max_ms']:.1f} ms max), "
      f"{play['fps']:.1f} frames/s shown at a display rate of {play['display_fps']:.1f}/s, "
      f"{play['simulated'] / ran:.3f} simulated s per wall s from its first callback "
      f"(at {play['first_tick'] * 1e3:+.0f} ms from the start, a frame time) to its last")

# 3. A run that lost contact: the page shows where and why.
lost = os.path.join(work, "lost.h5")
p = run("run", paper, "-q", "-o", lost, "--set", "t_end=2", "--set",
        "task.schedule=[{t: 0.2, grasp_force: 0}]", check=False)
assert p.returncode == 3
view(lost)
(c,) = check_page(os.path.join(work, "lost.html"), [0.1], "contact_lost")
# the replay runs to the run's last sample, the last point of the output
# grid (output.dt = 1 ms) before the status time
assert 0.2 < c["status_time"] < 2 and 0 <= c["status_time"] - c["t_last"] <= 0.001 + 1e-9, c
assert "contact_lost at t =" in c["status_text"], c["status_text"]

# 4. One run of a study.
study = os.path.join(work, "smoke.h5")
run("study", os.path.join(src, "studies", "smoke.yaml"), "-q", "-o", study)
view(study, "--run", "5", "-o", os.path.join(work, "run5.html"))
(d,) = check_page(os.path.join(work, "run5.html"), [0.9], "ok")
with h5py.File(study) as f:
    k = int(np.argmin(np.abs(f["time"][()] - d["t"])))
    assert np.allclose(d["object_position"], f["object_position"][5, k], rtol=1e-5, atol=1e-8)
    swept = [k for k in f.attrs["swept"].split("\n") if k]
    for key in swept:
        v = f[key][5]
        shown = v.decode() if isinstance(v, bytes) else f"{v:.6g}"
        assert f"{key} = {shown}" in d["swept_text"], (key, shown, d["swept_text"])
assert "run 5 of the study" in d["header"], d["header"]
# Several runs in one page, #run=K picks one (and the page's selector).
multi = os.path.join(work, "runs2-5.html")
frames_multi, _, _ = view(study, "--run", "2-3,5", "-o", multi)
(m4,) = check_page(multi, [0.9], "ok", fragment="#run=5")
assert m4["run"] == 5 and m4["runs"] == [2, 3, 5] and m4["missing_run"] is None, m4
with h5py.File(study) as f:
    k = int(np.argmin(np.abs(f["time"][()] - m4["t"])))
    assert np.allclose(m4["object_position"], f["object_position"][5, k], rtol=1e-5, atol=1e-8)
with Browser() as br:
    br.open("file://" + multi + "#run=7")
    p = br.evaluate("torsimView.probe()")
    assert p["run"] == 2 and p["missing_run"] == "7" and "is not in this page" in p["header"], p
    br.evaluate("(() => { const s = document.getElementById('runsel'); s.value = '3';"
                " s.dispatchEvent(new Event('change')); })()")
    br.wait_event("Page.loadEventFired")
    p = br.evaluate("torsimView.probe()")
    assert p["run"] == 3 and p["missing_run"] is None, p
    assert br.console_errors() == [], br.console_errors()
print(f"one page of runs 2, 3, 5 ({frames_multi} frames): #run=5 shows run 5, the selector reloads "
      f"with run 3, #run=7 says it is not in the page")
print(f"a contact-lost run and a study run render; the study run's header: {d['swept_text']}")

# 5. The plots: ticks on both axes, a legend, one unit per plot, and a
# range that the spikes of the paper run (utilization 46.6 at the θ step)
# do not squash: clipped, and the note says where the maximum was.
with Browser() as br:
    br.open("file://" + page)
    plots = br.evaluate("torsimView.plots()")
    assert br.console_errors() == [], br.console_errors()
with h5py.File(h5) as f:
    util_max = float(np.nanmax(f["friction_utilization"][()]))
    util_p99 = float(np.nanpercentile(f["friction_utilization"][()], 99))
for p in plots:
    assert p["present"] and len(p["yticks"]) >= 2 and len(p["xticks"]) >= 3, p
    assert p["legend"] and p["ink"] > 1000, p
    assert p["title"].count("[") <= 1, f"more than one unit on one axis: {p['title']}"
units = [p["unit"] for p in plots]
assert units == ["N", "mJ", "", "mm", "mrad"], units
util = plots[2]
assert util_max > 40 and util["hi"] < 0.5 * util_max and util["hi"] >= util_p99, (util, util_max)
assert f"max {util_max:.3g}" in util["note"] and "clipped" in util["note"], util["note"]
assert plots[0]["clipped"] == [] and plots[0]["note"].strip() == "", plots[0]
print(f"plots: ticks, legends, units {units}; utilization axis clipped at {util['hi']:.3g} "
      f"(its 99th percentile {util_p99:.3g}, max {util_max:.3g}): '{util['note']}'")

# 6. No layout jump: every part of the page stays where it was, frame after
# frame and while playing; the width follows the window.
with Browser() as br:
    br.open("file://" + page)
    rects = []
    for t in (0, 0.4, 3.0, 3.02, 5.5, 7.05, 9.99):
        br.evaluate(f"torsimView.seek({t})")
        rects.append(br.evaluate("torsimView.layout()"))
    br.evaluate("torsimView.play(0.5)")
    rects.append(br.evaluate("torsimView.layout()"))
    assert br.console_errors() == [], br.console_errors()
moved = {k: [r[k] for r in rects] for k in rects[0] if any(r[k] != rects[0][k] for r in rects)}
assert not moved, f"parts of the page moved between frames: {moved}"
widths = {}
for w in (900, 1400, 1900):
    with Browser(width=w) as br:
        br.open("file://" + page)
        lay = br.evaluate("torsimView.layout()")
        img, n, _ = cube_pixels(br.screenshot(), lay["scene"])
        assert br.console_errors() == [], br.console_errors()
    assert lay["scroll_width"] <= w, f"a window {w} px wide scrolls sideways: {lay}"
    assert n > 500, f"no cube drawn at a window {w} px wide"
    widths[w] = lay["scene"][2]
assert widths[900] < widths[1400] < widths[1900], widths
assert widths[1900] > 0.7 * 1900 - 400, widths
print(f"layout: nothing moved over {len(rects)} frames; scene width {widths} px for windows of "
      f"{list(widths)} px")

# 7. The camera from the URL: where it says, and the cube drawn where that
# camera projects it.
(e,) = check_page(page, [5.0], "ok", fragment="#camera=30,20,0.35")
cam = e["camera"]
assert abs(cam["azimuth"] - 30) < 1e-6 and abs(cam["elevation"] - 20) < 1e-6 and \
    abs(cam["distance"] - 0.35) < 1e-9, cam
print(f"camera from the URL: {cam}")

# 8. Without WebGL: a message in place of the scene, and the plots, gauges
# and faces drawn as ever, with no error.
with Browser(webgl=False) as br:
    br.open("file://" + page + "#t=4")
    p = br.evaluate("torsimView.probe()")
    plots = br.evaluate("torsimView.plots()")
    text = br.evaluate("document.getElementById('nogl').innerText")
    shot = matplotlib.image.imread(io.BytesIO(br.screenshot()))
    assert br.console_errors() == [] and p["errors"] == [], (br.console_errors(), p["errors"])
assert p["webgl"] is False and "WebGL" in text and "torsim view FILE --video" in text, (p, text)
assert p["t"] == 4 and all(q["ink"] > 1000 for q in plots), plots
x0, y0, w, h = (int(v) for v in p["scene_rect"])
assert w > 300 and h > 200, p["scene_rect"]
print(f"without WebGL: '{text.splitlines()[0]}', and {len(plots)} plots drawn")

# 9. Bad input: clear errors, nothing written.
def fails(args, words):
    p = run("view", *args, check=False)
    assert p.returncode != 0, (args, p.stdout)
    assert words in p.stderr, (args, p.stderr)
    return p.stderr.strip()

with open(os.path.join(work, "notes.txt"), "w") as f:
    f.write("not a torsim file\n")
with h5py.File(os.path.join(work, "other.h5"), "w") as f:
    f["x"] = np.arange(3.0)
msgs = [
    fails([os.path.join(work, "notes.txt")], "is not a torsim file (not HDF5"),
    fails([os.path.join(work, "other.h5")], "is not a torsim file (schema ''"),
    fails([os.path.join(work, "missing.h5")], "missing.h5: no such file"),
    fails([study], "is a study file (8 runs): give the run to show with --run K"),
    fails([study, "--run", "99"], "no run 99 in this study file (its runs are 0 to 7)"),
    fails([study, "--run", "1,x"], "--run must be a run index K, a list K,K,A-B or all, got '1,x'"),
    fails([study, "--run", "0-200"], "201 runs asked for one page (at most 100"),
    fails([study, "--run", "all", "--video", os.path.join(work, "all.mp4")], "film one run"),
    fails([h5, "--run", "1"], "is a run file (torsim-run/1): --run K is for a study file"),
    fails([h5, "-o", work], "is a folder: give the page's file name (e.g. "),
    fails([h5, "-o", "/proc/version"], "cannot write /proc/version (creating /proc/version.tmp"),
    fails([h5, "-o", os.path.join(work, "no", "such", "dir", "x.html")], "cannot write"),
    fails([h5, "--fps", "0"], "--fps must be in (0, 1000] frames per simulated second, got 0"),
]
assert not os.path.exists(os.path.join(work, "notes.html"))
print("bad input:\n  " + "\n  ".join(msgs))
