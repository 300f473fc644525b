"""`torsim run` says when an explicit integrator is held back by stiffness
(issue 36): over 1 s of wall time with many rejected or tiny steps, the
summary ends with a hint naming an implicit integrator; the run itself is the
config's (no switch). A run that is not slow gets no hint.

usage: test_stiffness_hint.py TORSIM SOURCE_DIR WORK_DIR"""
import os
import subprocess
import sys

torsim, src, work = sys.argv[1:4]
work = os.path.join(work, "stiffness_hint")
os.makedirs(work, exist_ok=True)
paper = os.path.join(src, "configs/paper-reference.yaml")  # dopri5 (the default is radau5)
stiff = ["--set", "contact.torsion.params.k_omega=1e9", "--set", "t_end=1.5"]


def run(*extra):
    r = subprocess.run([torsim, "run", paper, "-q", "-o", os.path.join(work, "r.h5"), *extra],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


def hints(out):
    return [line for line in out.splitlines() if line.strip().startswith("hint ")]


out = run(*stiff)  # dopri5 (paper.yaml's) at k_omega = 1e9: ~1.8 s, ~20 % rejected
assert "integrator           dopri5:" in out, out
hint = hints(out)
assert len(hint) == 1 and "looks stiff for dopri5" in hint[0] and "plugin: radau5" in hint[0], out
out = run(*stiff, "--set", "integrator={plugin: radau5, params: {rtol: 1.0e-6, atol: 1.0e-9}}")
assert "integrator           radau5:" in out and not hints(out), out
out = run("--set", "t_end=0.5")  # dopri5, not stiff, fast: no hint
assert not hints(out), out
print("a stiff dopri5 run: " + hint[0].strip())
