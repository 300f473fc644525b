#!/usr/bin/env python3
"""A fault costs one run: a study whose second run's plugin segfaults, hangs
or allocates without bound records that run (crashed / timeout /
out_of_memory, with its signal and the plugin that was running; out_of_memory
too for 1 TiB asked for while the run is set up) and finishes
the other three; --resume then has nothing to do. Worker processes give the
same numbers as worker threads, bit for bit; --resume --retry-failed runs the
failed run again and nothing else.

usage: test_crash_containment.py TORSIM SOURCE_DIR WORK_DIR FAULTY_PLUGIN_DIR [SANITIZERS]"""
import os
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np

torsim, src, work, plugins = sys.argv[1:5]
sanitized = len(sys.argv) > 5 and sys.argv[5]
work = os.path.join(work, "crash_containment")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
env = {**os.environ, "TORSIM_PLUGIN_PATH": plugins}
env.pop("TORSIM_STUDY_ISOLATION", None)  # worker processes: what this test is about


def spec(name, second, extra=""):
    path = os.path.join(work, name + ".yaml")
    faults = ["none", second, "none", "none"]
    values = ", ".join("{plugin: faulty, params: {fault: %s}}" % f for f in faults)
    with open(path, "w") as f:
        f.write(f"base: {src}/configs/paper-ramps.yaml\nset:\n  t_end: 0.5\n{extra}"
                f"axes:\n  - {{key: contact.torsion, values: [{values}]}}\ncombine: grid\n")
    return path


def study(path, out, *args, check=True):
    t0 = time.monotonic()
    r = subprocess.run([torsim, "study", path, "-o", out, "-q", "--jobs", "2", *args],
                       capture_output=True, text=True, env=env)
    if check:
        assert r.returncode == 0, (path, r.returncode, r.stdout, r.stderr)
    return r, time.monotonic() - t0


def rows(out):
    with h5py.File(out, "r") as f:
        status = f["status"]
        names = dict(zip(status.attrs["flag_values"].tolist(),
                         status.attrs["flag_meanings"].split()))
        st = [names[int(c)] for c in status[()]]
        msg = [m.decode() if isinstance(m, bytes) else m for m in f["status_message"][()]]
        sig = f["signal"][()].tolist() if "signal" in f else [float("nan")] * len(st)
        plug = ([p.decode() if isinstance(p, bytes) else p for p in f["fault_plugin"][()]]
                if "fault_plugin" in f else [""] * len(st))
        return st, msg, sig, plug


cases = [("segfault", "crashed", 11, [], "killed by SIGSEGV while torsion plugin 'faulty' ran"),
         ("hang", "timeout", 9, ["--run-timeout", "3"],
          "exceeded its time limit of 3 s (limits.run_seconds, --run-timeout) while torsion "
          "plugin 'faulty' ran")]
if not sanitized:  # a sanitizer's address space cannot be limited (documented)
    cases.append(("allocate", "out_of_memory", None, ["--run-memory", "3000"],
                  "exceeded its memory limit of 3000 MB"))
    # 1 TiB asked for while the run is set up (the plugin's constructor)
    cases.append(("allocate_at_setup", "out_of_memory", None, ["--run-memory", "3000"],
                  "torsion plugin 'faulty' (" + os.path.join(plugins, "torsim-plugin-torsion-faulty.so")
                  + ") ran out of memory while it was constructed: the run exceeded its memory "
                  "limit of 3000 MB"))
else:
    print(f"note: the memory-limit case is not run under sanitizers ({sanitized})")

for fault, status, sig, args, words in cases:
    out = os.path.join(work, fault + ".h5")
    r, seconds = study(spec(fault, fault), out, *args)
    st, msg, sigs, plug = rows(out)
    assert st == ["ok", status, "ok", "ok"], (fault, st, msg)
    assert words in msg[1], (fault, msg[1])
    if sig is not None:
        assert sigs[1] == sig, (fault, sigs)
        assert plug[1] == "torsion plugin 'faulty'", (fault, plug)
    assert "contained faults" in r.stdout, r.stdout
    assert not os.path.exists(out + ".parts")
    if fault == "segfault":  # a crashed run adds no series the study does not record
        study(spec("clean", "none"), os.path.join(work, "clean.h5"))
        with h5py.File(out) as a, h5py.File(os.path.join(work, "clean.h5")) as b:
            extra = sorted(set(a.keys()) - set(b.keys()))
            assert extra == ["fault_plugin", "signal"], extra
    # The study is done: --resume has nothing to run.
    r, seconds = study(spec(fault, fault), out, "--resume", *args)
    assert "is complete, nothing to resume" in r.stdout, r.stdout
    assert seconds < 5, seconds
    print(f"{fault}: run 1 recorded as {status} ({msg[1]}); the others ok; resume: nothing to do")

# Worker processes compute what worker threads compute, bit for bit.
good = spec("good", "none")
study(good, os.path.join(work, "process.h5"))
study(good, os.path.join(work, "thread.h5"), "--isolation", "thread")
with h5py.File(os.path.join(work, "process.h5")) as a, h5py.File(os.path.join(work, "thread.h5")) as b:
    assert sorted(a.keys()) == sorted(b.keys())
    for n in a.keys():
        if n in ("wall_time", "run_seconds"):
            continue
        x, y = a[n][()], b[n][()]
        if x.dtype.kind == "O":
            assert x.tolist() == y.tolist(), n + " differs"
        else:
            assert x.shape == y.shape and x.tobytes() == y.tobytes(), n + " differs"
print("process and thread isolation: every variable bit-identical")

# An interrupted study keeps its crashed run: --resume does not run it again;
# --resume --retry-failed runs it (and only it) again.
crash = spec("retry", "segfault")
out = os.path.join(work, "retry.h5")
parts = out + ".parts"
p = subprocess.Popen([torsim, "study", crash, "-o", out, "-q", "--jobs", "1"], env=env,
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
deadline = time.monotonic() + 120
while time.monotonic() < deadline and p.poll() is None:
    if os.path.isdir(parts) and len([f for f in os.listdir(parts) if f.endswith(".part")]) >= 2:
        break
    time.sleep(0.005)
p.send_signal(2)
so, se = p.communicate(timeout=120)
assert p.returncode == 130, ("the study was to be interrupted", p.returncode, so, se)
kept = sorted(f for f in os.listdir(parts) if f.endswith(".part"))
assert "run-0000001.part" in kept, kept
copy = os.path.join(work, "retry2.h5")
shutil.copytree(parts, copy + ".parts")
r, _ = study(crash, out, "--resume")
assert f"({4 - len(kept)} run now, {len(kept)} resumed)" in r.stdout, (kept, r.stdout)
assert "1 not ok" in r.stdout, r.stdout  # the resumed crashed run counts (it said 0)
assert rows(out)[0] == ["ok", "crashed", "ok", "ok"]
r, _ = study(crash, copy, "--resume", "--retry-failed")
assert f"({4 - len(kept) + 1} run now, {len(kept) - 1} resumed)" in r.stdout, (kept, r.stdout)
assert "retried              1 failed runs" in r.stdout, r.stdout
assert rows(copy)[0] == ["ok", "crashed", "ok", "ok"]
print(f"interrupted with {len(kept)} runs done: --resume keeps the crashed run, "
      "--retry-failed runs it again")
