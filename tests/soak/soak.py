#!/usr/bin/env python3
"""Soak: a study of RUNS short runs (default 5,000) in which a fault plugin
segfaults, hangs or leaks (allocates without bound) at ~1 % of the points
each, with the study's parent SIGKILLed and resumed 3 times along the way.

What must hold (each an assertion):
- exactly the faulty runs are recorded as such: segfault -> crashed (SIGSEGV,
  the plugin named), hang -> timeout, leak -> out_of_memory; every other run
  is ok;
- every other run is bit-identical, variable by variable, to a fault-free
  study of the same points;
- nothing is left behind: no FILE.parts, no FILE.tmp, no file in the private
  TMPDIR, no process of either study.

`cmake --build build --target soak` (not the README's test command); .ci/run
runs it as a stage of its own. It prints its figures (runs, faults, kills,
runs redone, times).

usage: soak.py TORSIM SOURCE_DIR WORK_DIR FAULTY_PLUGIN_DIR [RUNS]"""
import os
import random
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

torsim, src, work, plugins = sys.argv[1:5]
runs = int(sys.argv[5]) if len(sys.argv) > 5 else 5000
work = os.path.abspath(os.path.join(work, "soak"))
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
tmp = os.path.join(work, "tmp")  # the studies' TMPDIR: empty at the end
os.makedirs(tmp)
env = {**os.environ, "TORSIM_PLUGIN_PATH": plugins, "TMPDIR": tmp}
env.pop("TORSIM_STUDY_ISOLATION", None)  # worker processes: what the soak is about
RATE = 0.01  # of each fault
TIMEOUT = 2  # s, a hung run's limit (a run here takes ~2 ms)
MEMORY = 3000  # MB, a leaking run's limit

rng = random.Random(35)
faults = []
for _ in range(runs):
    u = rng.random()
    faults.append("segfault" if u < RATE else "hang" if u < 2 * RATE else
                  "allocate" if u < 3 * RATE else "none")
expected = {"none": "ok", "segfault": "crashed", "hang": "timeout", "allocate": "out_of_memory"}
angles = [0.42 + 0.1 * i / runs for i in range(runs)]  # every run its own point


def spec(name, faults):
    path = os.path.join(work, name + ".yaml")
    with open(path, "w") as f:
        f.write(f"# soak.py: {runs} runs of 0.3 s simulated, the fingertips spun from 0.05 s\n"
                f"base: {src}/configs/paper-ramps.yaml\nset:\n  t_end: 0.3\n  output.dt: 0.01\n"
                "  integrator: {plugin: radau5, params: {rtol: 1.0e-6, atol: 1.0e-9}}\n"
                "  task.schedule: [{t: 0.05, torsion: [1.0, -1.0], ramp: 0.1}]\n"
                f"limits: {{run_seconds: {TIMEOUT}, run_memory_mb: {MEMORY}}}\naxes:\n")
        f.write("  - {key: scenario.approach_angle, values: [%s]}\n"
                % ", ".join("[%.9f, %.9f]" % (a, a) for a in angles))
        f.write("  - {key: contact.torsion, values: [%s]}\ncombine: zip\n"
                % ", ".join("{plugin: faulty, params: {fault: %s}}" % x for x in faults))
    return path


def command(path, out, *extra):
    return [torsim, "study", path, "-o", out, "-q", "--jobs", "2", *extra]


def parts_done(out):
    try:
        return sum(1 for f in os.listdir(out + ".parts") if f.endswith(".part"))
    except FileNotFoundError:
        return 0


def our_processes():
    """Processes whose command line names this soak's folder (but not this script)."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                line = f.read().replace(b"\0", b" ").decode(errors="replace")
            with open(f"/proc/{pid}/stat") as f:
                zombie = f.read().split(")")[-1].split()[0] == "Z"
        except (FileNotFoundError, ProcessLookupError):
            continue
        if work in line and "soak.py" not in line and not zombie:
            found.append((int(pid), line))
    return found


def read(out):
    with h5py.File(out, "r") as f:
        names = dict(zip(f["status"].attrs["flag_values"].tolist(),
                         f["status"].attrs["flag_meanings"].split()))
        status = [names[int(c)] for c in f["status"][()]]
        data = {k: f[k][()] for k in f.keys() if isinstance(f[k], h5py.Dataset)}
    return status, data


# The fault-free study of the same points.
t0 = time.monotonic()
clean_out = os.path.join(work, "clean.h5")
subprocess.run(command(spec("clean", ["none"] * runs), clean_out), check=True, env=env,
               stdout=subprocess.DEVNULL)
t_clean = time.monotonic() - t0

# The faulty study, its parent SIGKILLed at ~1/4, 1/2 and 3/4 of the runs.
path = spec("faulty", faults)
out = os.path.join(work, "faulty.h5")
t0 = time.monotonic()
kills = []
for k in (1, 2, 3):
    extra = ["--resume"] if k > 1 else []
    p = subprocess.Popen(command(path, out, *extra), env=env, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True)
    target = k * runs // 4
    deadline = time.monotonic() + 600
    while parts_done(out) < target and p.poll() is None:
        assert time.monotonic() < deadline, f"kill {k}: stuck at {parts_done(out)} runs"
        time.sleep(0.01)
    assert p.poll() is None, f"the study ended before kill {k}: {p.stderr.read()}"
    p.kill()
    p.wait()
    p.stderr.close()
    # its workers die with it (their parent-death signal)
    deadline = time.monotonic() + 30
    while our_processes():
        assert time.monotonic() < deadline, f"kill {k}: left {our_processes()}"
        time.sleep(0.01)
    kills.append(parts_done(out))
r = subprocess.run(command(path, out, "--resume"), env=env, capture_output=True, text=True)
assert r.returncode == 0, (r.returncode, r.stderr)
t_faulty = time.monotonic() - t0
summary = r.stdout.strip().splitlines()

# Exactly the faulty runs are recorded as such; the others equal the clean study's.
status, data = read(out)
clean_status, clean = read(clean_out)
assert clean_status == ["ok"] * runs, sorted(set(clean_status))
wrong = [(i, faults[i], status[i]) for i in range(runs) if status[i] != expected[faults[i]]]
assert not wrong, f"{len(wrong)} runs recorded wrongly, e.g. {wrong[:5]}"
msg = [m.decode() for m in data["status_message"]]
for i in range(runs):
    if faults[i] == "segfault":
        assert data["signal"][i] == signal.SIGSEGV and "torsion plugin 'faulty'" in msg[i], msg[i]
    elif faults[i] == "hang":
        assert f"time limit of {TIMEOUT} s" in msg[i], msg[i]
    elif faults[i] == "allocate":
        assert f"memory limit of {MEMORY} MB" in msg[i], msg[i]
good = np.array([f == "none" for f in faults])
skip = {"wall_time", "run_seconds", "status_message", "signal", "fault_plugin"}
compared = 0
for name, x in clean.items():
    if name in skip or x.ndim == 0 or x.shape[0] != runs:
        continue
    y = data[name]
    assert x.shape == y.shape, name
    if x.dtype.kind in "OSU":
        assert x[good].tolist() == y[good].tolist(), name + " differs"
    else:
        assert x[good].tobytes() == y[good].tobytes(), name + " differs (bits)"
    compared += 1
assert compared > 20, compared

# Nothing left behind.
left = sorted(set(os.listdir(work)) - {"clean.yaml", "faulty.yaml", "clean.h5", "faulty.h5", "tmp"})
assert not left, left
assert os.listdir(tmp) == [], os.listdir(tmp)
assert our_processes() == [], our_processes()

n = {f: faults.count(f) for f in expected}
print(f"soak: {runs} runs ({n['segfault']} segfault, {n['hang']} hang, {n['allocate']} leak), "
      f"parent SIGKILLed at {kills[0]}, {kills[1]}, {kills[2]} runs done and resumed 3 times")
print(f"  every faulty run recorded as such ({n['segfault']} crashed, {n['hang']} timeout, "
      f"{n['allocate']} out_of_memory); the other {int(good.sum())} bit-identical to the "
      f"fault-free study in {compared} variables")
print("  nothing left: no .parts, no .tmp, TMPDIR empty, no process of either study")
print(f"  wall: fault-free study {t_clean:.1f} s, faulty study with its kills {t_faulty:.1f} s")
print("  last resume: " + " | ".join(s.strip() for s in summary[1:]))
