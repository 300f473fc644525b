#!/usr/bin/env python3
"""Whole-process benchmark (issue 16's targets): the wall time of whole torsim
processes, start-up to exit, medians of interleaved repeats, against the
targets:
  torsim --help, torsim plugins              <= 15 ms
  torsim run configs/paper.yaml, radau5 at rtol 1e-6, 1 ms grid, HDF5 written
                                             <= 50 ms (the run itself <= 25 ms)
  the CLI's cost per output sample           <= 0.6 us
Prints a table; exit 0 whatever the numbers (a benchmark, not a test).

usage: process_bench.py TORSIM SOURCE_DIR [REPEATS]
"""
import os
import statistics as st
import subprocess
import sys
import tempfile
import time

torsim, src = sys.argv[1:3]
repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 15
paper = os.path.join(src, "configs", "paper.yaml")
out = os.path.join(tempfile.mkdtemp(), "paper.h5")
fast = ["--set", "integrator={plugin: radau5, params: {rtol: 1.0e-6, atol: 1.0e-9}}"]

cases = {
    "torsim --help": ([torsim, "--help"], 15),
    "torsim plugins": ([torsim, "plugins"], 15),
    "torsim run paper (radau5 1e-6)": ([torsim, "run", paper, "-q", "-o", out, *fast], 50),
    "torsim run paper (dopri5, shipped)": ([torsim, "run", paper, "-q", "-o", out], None),
}
walls = {k: [] for k in cases}
runs = {k: [] for k in cases}
for _ in range(repeats):
    for name, (cmd, _) in cases.items():
        t0 = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        walls[name].append(time.perf_counter() - t0)
        if p.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed: {p.stderr}")
        for line in p.stdout.splitlines():
            if line.strip().startswith("wall time"):
                runs[name].append(float(line.split()[2]))
print(f"whole processes, medians of {repeats} (this machine):")
print(f"  {'process':38s} {'wall':>9s} {'run':>9s} {'target':>8s}")
for name, (_, target) in cases.items():
    w = st.median(walls[name]) * 1e3
    r = f"{st.median(runs[name]) * 1e3:7.1f} ms" if runs[name] else ""
    t = f"{target} ms" if target else ""
    print(f"  {name:38s} {w:6.1f} ms {r:>9s} {t:>8s}")
name = "torsim run paper (radau5 1e-6)"
samples = 10001
rest = st.median(walls[name]) - st.median(runs[name]) - st.median(walls["torsim --help"])
print(f"  the radau5 process outside its run and its start-up (config, plugins, HDF5 file): "
      f"{rest * 1e3:.1f} ms = {rest / samples * 1e6:.2f} us per output sample")
