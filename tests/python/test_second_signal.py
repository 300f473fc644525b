#!/usr/bin/env python3
"""A second SIGTERM (or SIGINT) stops any command within 2 s, whatever a plugin
is doing (issue 35). The first asks for a clean stop at the next step (a run)
or after the runs in flight (a study); a plugin that hangs never reaches one.
The second: `torsim run` exits 128 + signal with no FILE and no FILE.tmp; a
study gives its runs in flight up (their workers killed: none left behind),
keeps the runs it finished in FILE.parts, and --resume later runs only the
rest.

usage: test_second_signal.py TORSIM SOURCE_DIR WORK_DIR FAULTY_PLUGIN_DIR"""
import os
import shutil
import signal
import subprocess
import sys
import time

torsim, src, work, plugins = sys.argv[1:5]
work = os.path.join(work, "second_signal")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
env = {**os.environ, "TORSIM_PLUGIN_PATH": plugins}
env.pop("TORSIM_STUDY_ISOLATION", None)


def children(pid):
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    if int(f.read().rsplit(")", 1)[1].split()[1]) == pid:
                        out.append(int(d))
            except OSError:
                pass
    return out


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def twice(cmd, ready, sig=signal.SIGTERM):
    """Starts cmd, signals it once ready() (then 1 s more: the plugin hangs),
    checks it still runs 1 s later, signals again and returns (rc, seconds
    after the second signal, its output, the children it had)."""
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.monotonic() + 120  # (a sanitizer build is slow)
    while not ready() and time.monotonic() < deadline and p.poll() is None:
        time.sleep(0.05)
    time.sleep(1.0)
    kids = children(p.pid)
    p.send_signal(sig)
    time.sleep(1.0)
    assert p.poll() is None, ("the first signal stopped a hung plugin?", p.returncode, p.communicate())
    t0 = time.monotonic()
    p.send_signal(sig)
    out, err = p.communicate(timeout=30)
    return p.returncode, time.monotonic() - t0, out + err, kids


# torsim run: the plugin hangs once the fingertip spins (a torsion ramp from 0.05 s).
spin = "  task.schedule: [{t: 0.05, torsion: [1.0, -1.0], ramp: 0.1}]\n"
cfg = os.path.join(work, "hang.yaml")
with open(cfg, "w") as f:
    f.write(f"base: {src}/configs/paper-ramps.yaml\nset:\n" + spin +
            "  contact.torsion: {plugin: faulty, params: {fault: hang}}\n")
out = os.path.join(work, "hang.h5")
for sig in (signal.SIGTERM, signal.SIGINT):
    rc, dt, text, _ = twice([torsim, "run", cfg, "-o", out], lambda: True, sig)
    assert rc == 128 + sig, (rc, text)
    assert dt < 2, dt
    assert "stopped at once by a second signal" in text, text
    assert not os.path.exists(out) and not os.path.exists(out + ".tmp"), os.listdir(work)
    print(f"run: a second {signal.Signals(sig).name} stopped it in {dt:.2f} s, nothing left")

# torsim study: two quick runs, then two that hang (jobs 2, a run limit of an hour).
spec = os.path.join(work, "hang-study.yaml")
values = ", ".join("{plugin: faulty, params: {fault: %s}}" % f for f in ["none", "none", "hang", "hang"])
with open(spec, "w") as f:
    f.write(f"base: {src}/configs/paper-ramps.yaml\nset:\n  t_end: 0.5\n" + spin +
            f"limits: {{run_seconds: 3600}}\n"
            f"axes:\n  - {{key: contact.torsion, values: [{values}]}}\n")
sout = os.path.join(work, "hang-study.h5")
parts_dir = sout + ".parts"
done_two = lambda: os.path.isdir(parts_dir) and len([p for p in os.listdir(parts_dir) if p.endswith(".part")]) >= 2
rc, dt, text, kids = twice([torsim, "study", spec, "-o", sout, "--jobs", "2"], done_two)
assert rc == 128 + signal.SIGTERM, (rc, text)
assert dt < 2, dt
assert kids, "the study had no workers?"
time.sleep(0.2)
assert not any(alive(k) for k in kids), ("workers left behind", [k for k in kids if alive(k)])
parts = sorted(os.listdir(sout + ".parts"))
assert [p for p in parts if p.endswith(".part")] == ["run-0000000.part", "run-0000001.part"], parts
assert not os.path.exists(sout)
print(f"study: a second SIGTERM stopped it in {dt:.2f} s; runs 0 and 1 kept, no worker left")
print("ok")
