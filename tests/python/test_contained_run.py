#!/usr/bin/env python3
"""`torsim run` is contained like a study's run: it computes in a process of
its own, watched by the one started.

- A plugin that calls exit(0) or _Exit(0) mid-run: exit status 1, a message
  saying so (exit(): with the plugin that was running), nothing at -o, no
  OUT.tmp. In a study: that run `crashed`, saying the same.
- kill -9 of the run's process (the out-of-memory killer): the watching one
  says so, removes OUT.tmp and dies of SIGKILL too.
- kill -9 of the command: the run's process goes with it (its parent-death
  signal) and removes OUT.tmp.
- An OUT.tmp that nobody holds (left by a kill -9 of both, a machine that went
  down) is replaced, with a note; one a live run holds is refused.

usage: test_contained_run.py TORSIM SOURCE_DIR WORK_DIR FAULTY_PLUGIN_DIR [SANITIZERS]"""
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py

torsim, src, work, plugins = sys.argv[1:5]
work = os.path.join(work, "contained_run")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
env = {**os.environ, "TORSIM_PLUGIN_PATH": plugins}
ramps = os.path.join(src, "configs/paper-ramps.yaml")
SPIN = "task.schedule=[{t: 0.05, torsion: [1.0, -1.0], ramp: 0.1}]"  # the fault comes at once


def run_args(out, fault, t_end=0.3):
    return [torsim, "run", ramps, "-q", "-o", out, "--set", f"t_end={t_end}",
            "--set", f"contact.torsion={{plugin: faulty, params: {{fault: {fault}}}}}", "--set", SPIN]


def wait_for(what, cond, seconds=120):
    deadline = time.monotonic() + seconds
    while not cond():
        assert time.monotonic() < deadline, "waited too long for " + what
        time.sleep(0.01)


def children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(c) for c in f.read().split()]
    except FileNotFoundError:
        return []


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


# exit() and _Exit() from a plugin.
for fault, words in (("exit", "while running torsion plugin 'faulty'"),
                     ("exit_now", "it had loaded normal 'lumped-quadratic', torsion 'faulty'")):
    out = os.path.join(work, fault + ".h5")
    r = subprocess.run(run_args(out, fault), capture_output=True, text=True, env=env)
    assert r.returncode == 1, (fault, r.returncode, r.stderr)
    assert "ended with exit status 0 before the run finished: a plugin called exit() or _Exit()" \
        in r.stderr and words in r.stderr and "nothing written to " + out in r.stderr, r.stderr
    assert os.listdir(work) == [], os.listdir(work)
    print(f"torsim run, plugin calls {fault}: exit status 1, {r.stderr.strip()!r}")

study = os.path.join(work, "exits.yaml")
with open(study, "w") as f:
    f.write(f"base: {ramps}\nset:\n  t_end: 0.3\n  {SPIN.replace('=', ': ', 1)}\naxes:\n"
            "  - {key: contact.torsion, values: [{plugin: faulty, params: {fault: none}}, "
            "{plugin: faulty, params: {fault: exit}}, {plugin: faulty, params: {fault: exit_now}}]}\n")
sout = os.path.join(work, "exits.h5")
r = subprocess.run([torsim, "study", study, "-o", sout, "-q", "--jobs", "2"], capture_output=True,
                   text=True, env={k: v for k, v in env.items() if k != "TORSIM_STUDY_ISOLATION"})
assert r.returncode == 0, r.stderr
with h5py.File(sout) as f:
    names = dict(zip(f["status"].attrs["flag_values"].tolist(),
                     f["status"].attrs["flag_meanings"].split()))
    st = [names[int(c)] for c in f["status"][()]]
    msg = [m.decode() for m in f["status_message"][()]]
assert st == ["ok", "crashed", "crashed"], (st, msg)
assert all("before its run was done: a plugin called exit() or _Exit()" in m for m in msg[1:]), msg
assert "(torsion plugin 'faulty' was running)" in msg[1], msg
print(f"a study: both runs crashed: {msg[1]!r}")
os.remove(sout)

# kill -9 of the run's process, then of the command.
for victim in ("the run's process", "the command"):
    out = os.path.join(work, "killed.h5")
    p = subprocess.Popen(run_args(out, "none", t_end=1000), stderr=subprocess.PIPE, text=True,
                         env=env)
    wait_for("OUT.tmp", lambda: os.path.exists(out + ".tmp") and children(p.pid))
    child = children(p.pid)[0]
    if victim == "the run's process":
        os.kill(child, signal.SIGKILL)
        _, err = p.communicate(timeout=60)
        assert p.returncode == -signal.SIGKILL, (p.returncode, err)
        assert "the run's process was killed by SIGKILL" in err and "nothing written to " + out \
            in err, err
    else:
        p.kill()
        p.communicate(timeout=60)
        wait_for("the run's process to go", lambda: not alive(child), 30)
    wait_for("OUT.tmp to go", lambda: not os.path.exists(out + ".tmp"), 30)
    assert os.listdir(work) == [y for y in os.listdir(work) if y.endswith(".yaml")], os.listdir(work)
    print(f"kill -9 of {victim}: OUT.tmp removed, no process left")

# A stale OUT.tmp is replaced; a held one is refused.
out = os.path.join(work, "stale.h5")
with open(out + ".tmp", "wb") as f:
    f.write(b"\x89HDF half a file" * 1000)
r = subprocess.run(run_args(out, "none", t_end=0.2), capture_output=True, text=True, env=env)
assert r.returncode == 0, r.stderr
assert f"note: replaced {out}.tmp, left by a run that was killed" in r.stderr, r.stderr
assert os.path.exists(out) and not os.path.exists(out + ".tmp")
with h5py.File(out) as f:
    assert f["time"][-1] == 0.2
print("a stale OUT.tmp: replaced, with a note")

held = os.path.join(work, "held.h5")
p = subprocess.Popen(run_args(held, "none", t_end=1000), stderr=subprocess.PIPE, text=True, env=env)
wait_for("OUT.tmp", lambda: os.path.exists(held + ".tmp"))
r = subprocess.run(run_args(held, "none", t_end=0.2), capture_output=True, text=True, env=env)
assert r.returncode == 1, (r.returncode, r.stderr)
assert f"{held}.tmp is being written by another run" in r.stderr, r.stderr
assert os.path.exists(held + ".tmp") and p.poll() is None  # the first run's file is untouched
p.send_signal(signal.SIGTERM)
_, err = p.communicate(timeout=60)
assert p.returncode == 143 and "interrupted" in err, (p.returncode, err)
assert not os.path.exists(held + ".tmp") and not os.path.exists(held)
print("OUT.tmp held by a live run: a second run to it is refused, the first one's file untouched")
