#!/usr/bin/env python3
"""torsim.run against `torsim run` on the paper scenario, and a Python controller
against the C++ one (issue: Python module). Medians of interleaved repeats.

usage: python_bench.py TORSIM SOURCE_DIR [REPEATS]   (PYTHONPATH: the torsim package)
"""
import os
import statistics as st
import subprocess
import sys
import tempfile
import textwrap
import time

import torsim
from torsim.controllers import PaperController

torsim_bin, src = sys.argv[1:3]
repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 9
paper = os.path.join(src, "configs", "paper.yaml")
tmp = tempfile.mkdtemp()


def cli_run():
    t0 = time.perf_counter()
    p = subprocess.run([torsim_bin, "run", paper, "-q", "-o", f"{tmp}/cli.h5"], check=True,
                       capture_output=True, text=True)
    whole = time.perf_counter() - t0
    wall = float(next(l for l in p.stdout.splitlines() if "wall time" in l).split()[2])
    return whole, wall


def cli_start():
    t0 = time.perf_counter()
    subprocess.run([torsim_bin, "--help"], check=True, capture_output=True)
    return time.perf_counter() - t0


torsim.run(paper, set={"t_end": 0.01})  # the registry is scanned once per process
rows = {k: [] for k in ("cli_whole", "cli_wall", "cli_start", "py_call", "py_wall", "py_out")}
for _ in range(repeats):
    w, r = cli_run()
    rows["cli_whole"].append(w)
    rows["cli_wall"].append(r)
    rows["cli_start"].append(cli_start())
    t0 = time.perf_counter()
    ds = torsim.run(paper)
    rows["py_call"].append(time.perf_counter() - t0)
    rows["py_wall"].append(float(ds.attrs["wall_time"]))
    t0 = time.perf_counter()
    torsim.run(paper, output=f"{tmp}/py.h5")
    rows["py_out"].append(time.perf_counter() - t0)
    del ds
m = {k: st.median(v) for k, v in rows.items()}
cli_work = m["cli_whole"] - m["cli_start"]
print(f"paper run (dopri5, 10 s, 1 ms grid), medians of {repeats}:")
print(f"  run_simulation wall time   CLI {m['cli_wall'] * 1e3:7.1f} ms   torsim.run "
      f"{m['py_wall'] * 1e3:7.1f} ms   ({100 * (m['py_wall'] / m['cli_wall'] - 1):+.1f} %)")
print(f"  CLI process {m['cli_whole'] * 1e3:.1f} ms - start-up {m['cli_start'] * 1e3:.1f} ms = "
      f"{cli_work * 1e3:.1f} ms (config, run, file)")
print(f"  torsim.run() call          {m['py_call'] * 1e3:7.1f} ms (config, run, Dataset; "
      f"{100 * (m['py_call'] / cli_work - 1):+.1f} % of the CLI's)")
print(f"  torsim.run(output=...)     {m['py_out'] * 1e3:7.1f} ms (config, run, file, Dataset; "
      f"{100 * (m['py_out'] / cli_work - 1):+.1f} % of the CLI's)")

# A Python controller: the cost of one call over the C++ plugin's.
law = PaperController()
calls = [0]


def counted(f, s, o):
    calls[0] += 1
    return law.evaluate(f, s, o)


short = {"t_end": 2}
cpp, py = [], []
for _ in range(3):
    t0 = time.perf_counter()
    torsim.run(paper, set=short)
    cpp.append(time.perf_counter() - t0)
    calls[0] = 0
    t0 = time.perf_counter()
    torsim.run(paper, set=short, controller=counted)
    py.append(time.perf_counter() - t0)
per_call = (st.median(py) - st.median(cpp)) / calls[0]
print("Python controller (torsim.controllers.PaperController), 2 s of the paper run:")
print(f"  {calls[0]} calls, run {st.median(cpp) * 1e3:.0f} ms with the C++ plugin, "
      f"{st.median(py) * 1e3:.0f} ms with Python: {per_call * 1e6:.1f} us more per call")

# torsim.Simulation: what a step call costs beside the run's own work, one
# output step (1 ms) per call over the whole paper run.
whole, stepped, stepped_nosample = [], [], []
for _ in range(3):
    t0 = time.perf_counter()
    torsim.run(paper)
    whole.append(time.perf_counter() - t0)
    sim = torsim.Simulation(paper)
    t0 = time.perf_counter()
    while not sim.finished:
        sim.step(1e-3)          # returns the sample dict
    stepped.append(time.perf_counter() - t0)
    sim = torsim.Simulation(paper)
    c = sim._c
    t0 = time.perf_counter()
    while not c.finished:
        c.advance_to(c.time + 1e-3 + 1e-12)   # the step alone, no sample built
    stepped_nosample.append(time.perf_counter() - t0)
n = 10000
print("torsim.Simulation, the paper run in 10,000 steps of 1 ms:")
print(f"  whole run {st.median(whole) * 1e3:.0f} ms; stepped {st.median(stepped) * 1e3:.0f} ms: "
      f"{(st.median(stepped) - st.median(whole)) / n * 1e6:.1f} us per step() call "
      f"({(st.median(stepped_nosample) - st.median(whole)) / n * 1e6:.1f} us of it the step "
      f"itself, the rest the sample's arrays)")

# Peak memory: the Dataset holds the run's buffers, no second copy of the series.
script = textwrap.dedent(f"""
    import torsim
    hwm = lambda: int(open("/proc/self/status").read().split("VmHWM:")[1].split()[0]) * 1024
    torsim.run({paper!r}, set={{"t_end": 0.01}})
    before = hwm()
    ds = torsim.run({paper!r})
    print(hwm() - before, sum(v.nbytes for v in ds.data_vars.values()),
          ds.sizes["time"] * torsim._torsim.sample_bytes)
    """)
grown, series, samples = map(int, subprocess.run([sys.executable, "-c", script], check=True,
                                                 capture_output=True, text=True).stdout.split())
print(f"peak memory of torsim.run: +{grown / 1e6:.1f} MB = samples {samples / 1e6:.1f} MB + "
      f"series {series / 1e6:.1f} MB + {(grown - samples - series) / 1e6:.1f} MB")
