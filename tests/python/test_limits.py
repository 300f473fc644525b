#!/usr/bin/env python3
"""A study's default per-run memory limit follows what the process may use
(issue 35): the least of its memory cgroup's limit, RLIMIT_AS and RAM, over
the workers actually started — under Slurm's --mem or a container a leaking
run is recorded out_of_memory by the study, not OOM-killed as "crashed". A
share too small to start a run is an error, as is a study too large to hold;
out-of-range --run-memory,
--run-timeout and --jobs are refused.

usage: test_limits.py TORSIM SOURCE_DIR WORK_DIR FAULTY_PLUGIN_DIR [SANITIZERS]"""
import os
import resource
import shutil
import subprocess
import sys

import h5py

torsim, src, work, plugins = sys.argv[1:5]
sanitized = len(sys.argv) > 5 and sys.argv[5]
work = os.path.join(work, "limits")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
env = {**os.environ, "TORSIM_PLUGIN_PATH": plugins}
env.pop("TORSIM_STUDY_ISOLATION", None)
smoke = os.path.join(src, "studies", "smoke.yaml")

# Out-of-range values: refused with the ranges, nothing written.
for args in (["--run-memory", "inf"], ["--run-memory", "1e308"], ["--run-memory", "nan"],
             ["--run-timeout", "1e20"], ["--jobs", "5000"]):
    r = subprocess.run([torsim, "study", smoke, "-o", f"{work}/bad.h5", *args], capture_output=True,
                       text=True, env=env)
    assert r.returncode == 2 and ("--run-memory" in r.stderr or "--jobs" in r.stderr), (args, r.stderr)
    assert not os.path.exists(f"{work}/bad.h5"), args
print("out-of-range limits refused")

if sanitized:  # a sanitizer's shadow memory cannot live under an address-space limit
    print(f"note: the memory-limit cases are not run under sanitizers ({sanitized})")
    sys.exit(0)


def leaking_study(name):
    path = os.path.join(work, name + ".yaml")
    values = ", ".join("{plugin: faulty, params: {fault: %s}}" % f for f in ["none", "allocate"])
    with open(path, "w") as f:
        f.write(f"base: {src}/configs/paper-ramps.yaml\nset:\n  t_end: 5.5\n"
                f"axes:\n  - {{key: contact.torsion, values: [{values}]}}\n")
    return path


def statuses(out):
    with h5py.File(out) as f:
        names = dict(zip(f["status"].attrs["flag_values"].tolist(), f["status"].attrs["flag_meanings"].split()))
        msgs = [m.decode() if isinstance(m, bytes) else m for m in f["status_message"][()]]
        return [names[int(c)] for c in f["status"][()]], msgs


def limit_as(mb):
    return lambda: resource.setrlimit(resource.RLIMIT_AS, (mb << 20, mb << 20))


# RLIMIT_AS 3000 MB, two workers: each run may use 1500 MB.
out = f"{work}/as.h5"
r = subprocess.run([torsim, "study", leaking_study("as"), "-o", out, "-q", "--jobs", "2"],
                   capture_output=True, text=True, env=env, preexec_fn=limit_as(3000))
assert r.returncode == 0, (r.returncode, r.stderr)
st, msg = statuses(out)
assert st == ["ok", "out_of_memory"], (st, msg)
assert "memory limit of 1500 MB" in msg[1], msg[1]
print("RLIMIT_AS 3000 MB, 2 workers: the leaking run out_of_memory at 1500 MB")

# A share too small to start a run: an error, before any run.
r = subprocess.run([torsim, "study", smoke, "-o", f"{work}/small.h5", "-q", "--jobs", "8"],
                   capture_output=True, text=True, env=env, preexec_fn=limit_as(1600))
assert r.returncode != 0 and "leaves 200 MB of memory per run" in r.stderr, (r.returncode, r.stderr)
assert not os.path.exists(f"{work}/small.h5")
print("RLIMIT_AS 1600 MB, 8 workers: refused (200 MB a run)")

# A study too large for the memory: refused at once, before it is expanded (1e6 runs held
# 4 GB after 30 s with no run done); a shard of it that fits runs.
huge = os.path.join(work, "huge.yaml")
with open(huge, "w") as f:
    f.write(f"base: {src}/configs/paper.yaml\nset: {{t_end: 0}}\naxes:\n"
            "  - {key: contact.torsion.params.k_omega, linspace: [1, 100, 300]}\n"
            "  - {key: task.grasp_force, linspace: [0.4, 0.6, 300]}\n")
import time
t0 = time.monotonic()
r = subprocess.run([torsim, "study", huge, "-o", f"{work}/huge.h5", "-q"], capture_output=True, text=True,
                   env=env, preexec_fn=limit_as(3000), timeout=60)
assert r.returncode != 0 and "90000 runs would hold ~2109 MB before any runs" in r.stderr, r.stderr
assert time.monotonic() - t0 < 5 and not os.path.exists(f"{work}/huge.h5.parts")
print("90,000 runs under RLIMIT_AS 3000 MB: refused at once with the size")

# A memory cgroup (v1 or v2) limit, where this machine lets the test make one.
cg = None
for base, limit_file in (("/sys/fs/cgroup/memory", "memory.limit_in_bytes"), ("/sys/fs/cgroup", "memory.max")):
    d = os.path.join(base, f"torsim-test-{os.getpid()}")
    try:
        os.mkdir(d)
        with open(os.path.join(d, limit_file), "w") as f:
            f.write(str(2400 << 20))
        cg = d
        break
    except OSError:
        if os.path.isdir(d):
            os.rmdir(d)
if cg is None:
    print("note: no memory cgroup can be made here; the cgroup case is not run")
else:
    try:
        out = f"{work}/cg.h5"
        enter = f"echo $$ > {cg}/cgroup.procs && exec \"$@\""
        r = subprocess.run(["sh", "-c", enter, "sh", torsim, "study", leaking_study("cg"), "-o", out, "-q",
                            "--jobs", "2"], capture_output=True, text=True, env=env)
        assert r.returncode == 0, (r.returncode, r.stderr)
        st, msg = statuses(out)
        assert st == ["ok", "out_of_memory"], (st, msg)
        assert "memory limit of 1200 MB" in msg[1], msg[1]
        print(f"memory cgroup of 2400 MB ({cg}), 2 workers: the leaking run out_of_memory at 1200 MB")
    finally:
        os.rmdir(cg)
print("ok")
