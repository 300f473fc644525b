#!/usr/bin/env python3
"""Instruction counts (valgrind's callgrind) for issue 16's per-call figures:
  one right-hand-side evaluation (BM_RightHandSide's calls of
  HandSystem::evaluate, inclusive);
  one output sample in the CLI: the whole `torsim run` process's instructions
  with radau5 at rtol 1e-3 on a 1 ms grid minus on a 10 ms grid (the steps do
  not depend on the grid), over the 9,000 samples between them, and each
  thread's share (the run's; the file's, which loads HDF5 and writes);
  the whole paper process (radau5 1e-3, 1 ms grid, HDF5 written).

Why beside the timings: the same instructions can run several per cent
faster or slower depending on where the linker places the hot functions of
libtorsim_core and libtorsim_sdk, so two
builds' nanoseconds compare only together with their instruction counts,
which do not move with placement. Counts are the same from run to run up to
a few hundred instructions (the environment, the file's name).

usage: instructions_bench.py TORSIM TORSIM_BENCH SOURCE_DIR
Needs valgrind (Debian package valgrind); exits 1 with that message without it.
Prints a table; exit 0 whatever the numbers (a benchmark, not a test).
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

if len(sys.argv) != 4:
    sys.exit(__doc__)
torsim, bench, src = sys.argv[1:4]
if shutil.which("valgrind") is None or shutil.which("callgrind_annotate") is None:
    sys.exit("instructions_bench: valgrind and callgrind_annotate not found (Debian package valgrind)")
work = tempfile.mkdtemp(prefix="torsim_instructions_")


def callgrind(cmd, name, threads=False):
    """Runs cmd under callgrind; returns the profile's path and the total instructions
    (with threads: the total and each thread's, in the order they started)."""
    out = os.path.join(work, name + ".callgrind")
    p = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}"] +
                       (["--separate-threads=yes"] if threads else []) + cmd,
                       capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"instructions_bench: {' '.join(cmd)} failed under callgrind (exit {p.returncode}):\n"
                 f"{p.stderr[-2000:]}")
    m = re.search(r"Collected : (\d+)", p.stderr)
    if m is None:
        sys.exit(f"instructions_bench: no instruction total in callgrind's output for {name}:\n{p.stderr[-2000:]}")
    if not threads:
        return out, int(m.group(1))
    per_thread = []
    for k in range(1, 100):
        part = f"{out}-{k:02d}"
        if not os.path.exists(part):
            break
        with open(part) as f:
            t = re.search(r"^totals: (\d+)", f.read(), re.M)
        per_thread.append(int(t.group(1)) if t else 0)
    return out, (int(m.group(1)), per_thread)


def calls_of(profile, function):
    """Inclusive instructions and calls of `function` over all its callers."""
    tree = subprocess.run(["callgrind_annotate", "--tree=caller", "--inclusive=yes", profile],
                          capture_output=True, text=True, check=True).stdout
    ir = calls = 0
    # Caller lines: "  8,487,910 (10.75%)  <   ???:caller (1,888x) [lib]" above the
    # function's own line "  8,487,910 (10.75%)  *  ???:function [lib]".
    lines = tree.splitlines()
    for i, line in enumerate(lines):
        if "*" in line.split(":", 1)[0] and function in line:
            for up in range(i - 1, -1, -1):
                m = re.match(r"\s*([\d,]+)\s+(?:\(\s*[\d.]+%\)\s+)?<\s.*\(([\d,]+)x\)", lines[up])
                if m is None:
                    break
                ir += int(m.group(1).replace(",", ""))
                calls += int(m.group(2).replace(",", ""))
    return ir, calls


# 0.3 s, not less: under valgrind the first iteration alone (the evaluation's
# code translated on first use) can take longer than a shorter minimum, and
# the benchmark then stops after it (seen under a loaded CI: no full
# evaluation counted). Google Benchmark 1.7 has no fixed iteration count flag.
rhs_profile, _ = callgrind([bench, "--benchmark_filter=^BM_RightHandSide$", "--benchmark_min_time=0.3"],
                           "rhs")
rhs_ir, rhs_calls = calls_of(rhs_profile, "torsim::HandSystem::evaluate(")
if rhs_calls == 0:
    sys.exit(f"instructions_bench: no call of torsim::HandSystem::evaluate found in the benchmark's "
             f"profile {rhs_profile} (kept)")

paper = os.path.join(src, "configs", "paper.yaml")
radau5 = ["--set", "integrator={plugin: radau5, params: {rtol: 1.0e-3}}"]
totals = {}
for grid in ("0.001", "0.01"):
    out = os.path.join(work, f"paper_{grid}.h5")
    _, totals[grid] = callgrind([torsim, "run", paper, "-q", "-o", out] + radau5 + ["--set", f"output.dt={grid}"],
                                f"run_{grid}", threads=True)
    os.remove(out)
shutil.rmtree(work)

print("instructions (callgrind), this build:")
print(f"  one right-hand side (HandSystem::evaluate, {rhs_calls} calls): {rhs_ir / rhs_calls:,.0f}")
fine, coarse = totals["0.001"], totals["0.01"]
print(f"  one output sample in the CLI (radau5 1e-3, 1 ms minus 10 ms grid, over 9,000 samples): "
      f"{(fine[0] - coarse[0]) / 9000:,.0f}")
names = ["the run's thread", "the file's thread (loads HDF5, writes the samples)"]
for k, (a, b) in enumerate(zip(fine[1], coarse[1])):
    name = names[k] if k < len(names) else f"thread {k + 1}"
    print(f"    on {name}: {(a - b) / 9000:,.0f}")
print(f"  the whole paper process (radau5 1e-3, 1 ms grid, HDF5 written): {fine[0] / 1e6:,.1f} M")
