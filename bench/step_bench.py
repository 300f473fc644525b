#!/usr/bin/env python3
"""The cost of stepping from Python (issue 37): the paper run whole
(torsim.run) against the same run stepped by torsim.Simulation at every
output time (10,000 advance_to calls), and against 1,000 calls of 10 ms;
the overhead per call is the difference over the number of calls. Medians of
interleaved repeats.

usage: step_bench.py SOURCE_DIR [REPEATS]   (PYTHONPATH: the torsim package)
"""
import os
import statistics as st
import sys
import time

import torsim

src = sys.argv[1]
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 7
paper = os.path.join(src, "configs", "paper.yaml")


def whole():
    t0 = time.perf_counter()
    torsim.run(paper)
    return time.perf_counter() - t0


def stepped(dt):
    sim = torsim.Simulation(paper)
    t0 = time.perf_counter()
    n = 0
    while not sim.finished:
        sim.advance_to(min(sim.end_time, round((n + 1) * dt, 9)))
        n += 1
    sim.dataset()
    return time.perf_counter() - t0, n


runs = {"whole": [], "1ms": [], "10ms": []}
calls = {}
for _ in range(repeats):
    runs["whole"].append(whole())
    for name, dt in (("1ms", 1e-3), ("10ms", 1e-2)):
        t, n = stepped(dt)
        runs[name].append(t)
        calls[name] = n
w = st.median(runs["whole"])
print(f"torsim.run (whole 10 s paper run): {1e3 * w:.1f} ms")
for name in ("1ms", "10ms"):
    m = st.median(runs[name])
    print(f"stepped every {name} ({calls[name]} advance_to calls): {1e3 * m:.1f} ms, "
          f"overhead {1e6 * (m - w) / calls[name]:.2f} us per call")
