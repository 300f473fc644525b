#!/usr/bin/env python3
"""Whole-process benchmark (issue 16's targets): the wall time of whole torsim
processes, start-up to exit, medians of interleaved repeats, against the
targets:
  torsim --help, torsim plugins              <= 15 ms
  torsim run configs/paper.yaml at 1e-6 relative accuracy of the final state,
  1 ms grid, HDF5 written                    <= 50 ms (the run itself <= 25 ms)
  the CLI's cost per output sample           <= 0.6 us
The paper run is timed with the shipped integrator (dopri5, rtol 1e-8) and
with radau5 at rtol 1e-3 (final state 2.8e-8 from a dopri5 rtol 1e-12
reference: the fastest setting at 1e-6) and 1e-6. `torsim run --timings`
splits each process after main(): plugins found, config read, plugins loaded,
the run (samples streamed to the file), the file finished. The cost of one
output sample in the CLI, radau5's steps not depending on the grid, is taken
from a 1 ms minus a 10 ms grid over the 9,000 samples between them: on the
run's thread (computing the sample and handing it to the file's thread,
DeferredRunFile: the run phase's wall time, and that thread's CPU time from
--timings), on the file's thread beside it (its CPU time giving the file the
samples, from --timings), and the whole process's CPU time (user + system); the run phase's and the
run thread's figures also as the median of the paired repeats' differences
and from the fastest repeat of each grid (less exposed to slow minutes of a
shared machine, when other load stretches some repeats).
(Not the process's wall time: `torsim run` loads HDF5 on that second thread
while the run computes, so a 10 ms-grid run can end before its file opens and
wait in "file written".) Beside it, what the kernel alone charges for those
samples' bytes: a plain write of as many bytes into a new file, in a new
process.
Each run writes a new file (the last one removed first, untimed), and one
case writes over its last file, as re-running into the same -o does.
Also prints how fast one fixed loop runs pinned to each CPU (on a virtual
machine one CPU can be slower than another) and how fast this machine gives a
process fresh memory (first touch of anonymous pages, 4 KiB and transparent
huge pages, each in a new process): the rate can drift between days, so
numbers from different days compare only with it beside them.
Prints a table; exit 0 whatever the numbers (a benchmark, not a test).

usage: process_bench.py TORSIM SOURCE_DIR [REPEATS]
"""
import os
import re
import resource
import statistics as st
import subprocess
import sys
import tempfile
import time

torsim, src = sys.argv[1:3]
repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 15
paper = os.path.join(src, "configs", "paper.yaml")
out = os.path.join(tempfile.mkdtemp(), "paper.h5")


def radau5(rtol):
    atol = ", atol: 1.0e-9" if rtol < 1e-4 else ""
    return ["--set", f"integrator={{plugin: radau5, params: {{rtol: {rtol}{atol}}}}}"]


run = [torsim, "run", paper, "-q", "-o", out, "--timings"]
# Each run writes a new file: the last run's is removed first, untimed. The
# one case marked "over its last file" keeps it, so that its process also
# replaces that file (what re-running into the same -o costs: the file system
# frees the old file's blocks in the unlink, slow on an ext4 mounted with
# `discard`).
OVER = "run paper, radau5 1e-3, over its last file"
FINE, COARSE = "run paper, radau5 1e-3 (final 2.8e-8)", "run paper, radau5 1e-3, 10 ms grid"
GRIDS = (1, 2, 5, 10)  # [ms] the output grids of the per-sample slope
# The vCPU of the "one vCPU" cases (the last this process may use); none
# where the affinity cannot be set, and then no such cases.
ONE = max(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None


def grid_case(g, one_vcpu=False):
    """The case of the radau5 1e-3 paper run on a g ms grid (one_vcpu: the process pinned to ONE)."""
    if one_vcpu:
        return f"run paper, radau5 1e-3, {g} ms grid, one vCPU"
    return {1: FINE, 10: COARSE}.get(g, f"run paper, radau5 1e-3, {g} ms grid")


cases = {
    "torsim --help": ([torsim, "--help"], 15),
    "torsim plugins": ([torsim, "plugins"], 15),
    FINE: (run + radau5(1.0e-3), 50),
    OVER: (run + radau5(1.0e-3), None),
    # The other grids of the per-sample slope, and all of them with the
    # process on one vCPU (its threads never run at once), below the table.
    **{grid_case(g): (run + radau5(1.0e-3) + ["--set", f"output.dt={g / 1000}"], None) for g in GRIDS[1:]},
    **({grid_case(g, True): (run + radau5(1.0e-3) + ["--set", f"output.dt={g / 1000}"], None) for g in GRIDS}
       if ONE is not None else {}),
    "run paper, radau5 1e-6": (run + radau5(1.0e-6), None),
    "run paper, shipped (dopri5 1e-8)": (run, None),
}
PINNED = {grid_case(g, True) for g in GRIDS} if ONE is not None else set()
walls = {k: [] for k in cases}
cpus = {k: [] for k in cases}
phases = {k: {} for k in cases}
writer = {k: [] for k in cases}  # the file's thread's CPU for the samples [ms]
runner = {k: [] for k in cases}  # the run's thread's CPU in the run [ms]
sizes = {}
for _ in range(repeats):
    for name, (cmd, _) in cases.items():
        if name != OVER and os.path.exists(out):
            os.remove(out)
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        pin = (lambda: os.sched_setaffinity(0, {ONE})) if name in PINNED else None
        p = subprocess.run(cmd, capture_output=True, text=True, preexec_fn=pin)
        walls[name].append(time.perf_counter() - t0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus[name].append(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
        if p.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed: {p.stderr}")
        if os.path.exists(out):
            sizes[name] = os.path.getsize(out)
        for line in p.stdout.splitlines():
            m = re.search(r"the run's ([0-9.]+) ms CPU.*written in ([0-9.]+) ms CPU", line)
            if m:
                runner[name].append(float(m.group(1)))
                writer[name].append(float(m.group(2)))
            if line.strip().startswith("timings (ms)"):
                for key, value in re.findall(r" ([a-z(), ]+?) ([0-9.]+),?", line.split("(ms)", 1)[1]):
                    phases[name].setdefault(key.strip(), []).append(float(value))


# First touch of 64 MiB of fresh anonymous memory in a new process, one write
# per 4 KiB page, minus a second pass over the same pages (the loop itself).
TOUCH = """
import mmap, sys, time
n = 64 << 20
m = mmap.mmap(-1, n, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS)  # (shared: no THP)
if sys.argv[1] == "huge":
    m.madvise(mmap.MADV_HUGEPAGE)
passes = []
for _ in range(2):
    t = time.perf_counter()
    for i in range(0, n, 4096):
        m[i] = 1
    passes.append(time.perf_counter() - t)
print(n / (passes[0] - passes[1]) / 1e6)
"""


def first_touch(kind):
    rates = [float(subprocess.run([sys.executable, "-c", TOUCH, kind], capture_output=True, text=True,
                                  check=True).stdout) for _ in range(3)]
    return st.median(rates)


WRITE = """
import os, sys, time
n, path = int(sys.argv[1]), sys.argv[2]
block = b"\\1" * 16384
t = time.process_time()
fd = os.open(path, os.O_CREAT | os.O_TRUNC | os.O_WRONLY)
for _ in range(n // len(block)):
    os.write(fd, block)
os.write(fd, block[:n % len(block)])
os.close(fd)
print(time.process_time() - t)
"""


def write_cost(n, path):
    """CPU seconds a new process spends writing n bytes into a new file at path (removed after)."""
    cost = float(subprocess.run([sys.executable, "-c", WRITE, str(n), path], capture_output=True, text=True,
                                check=True).stdout)
    os.remove(path)
    return cost


small, huge = first_touch("small"), first_touch("huge")
print(f"fresh memory on this machine now (first touch, median of 3 new processes): "
      f"{small:.0f} MB/s in 4 KiB pages ({4096 / small:.1f} us a page fault), "
      f"{huge:.0f} MB/s in 2 MiB pages")

# The same fixed loop pinned to each CPU in turn: on a virtual machine one CPU
# can run the same code slower than another, and a process lands on either.
# Shown so that a slow table can be told from a slow CPU.
SPIN = "import time\nt = time.perf_counter()\nx = 0\nfor i in range(2000000): x += i\nprint(time.perf_counter() - t)"


def spin(cpu):
    def pin():
        os.sched_setaffinity(0, {cpu})
    return st.median(float(subprocess.run([sys.executable, "-c", SPIN], capture_output=True, text=True,
                                          check=True, preexec_fn=pin).stdout) for _ in range(3))


if hasattr(os, "sched_getaffinity"):
    cpu_ids = sorted(os.sched_getaffinity(0))
    print("the same loop on each CPU (median of 3, ms): " +
          ", ".join(f"CPU {c} {spin(c) * 1e3:.0f}" for c in cpu_ids))
print(f"whole processes, medians of {repeats} (this machine), ms:")
print(f"  {'process':44s} {'wall':>7s} {'CPU':>7s} {'target':>7s}  after main(): phases")
for name, (_, target) in cases.items():
    w = st.median(walls[name]) * 1e3
    t = f"{target}" if target else ""
    ph = ", ".join(f"{k} {st.median(v):.1f}" for k, v in phases[name].items())
    c = st.median(cpus[name]) * 1e3
    print(f"  {name:44s} {w:7.1f} {c:7.1f} {t:>7s}  {ph}")
fine, coarse = st.median(cpus[FINE]), st.median(cpus[COARSE])
print(f"  one output sample in the CLI, radau5 1e-3, 1 ms minus 10 ms grid over 9,000 samples:")
print(f"    on the run's thread, the run phase's wall time: "
      f"{(st.median(phases[FINE]['run']) - st.median(phases[COARSE]['run'])) / 9000 * 1e3:.2f} us "
      f"(target 0.6 us)")
if writer[FINE] and writer[COARSE]:  # (a build that writes on the run's thread prints none)
    print(f"    on the run's thread, its CPU time: "
          f"{(st.median(runner[FINE]) - st.median(runner[COARSE])) / 9000 * 1e3:.2f} us")
    print(f"    on the file's thread beside it, its CPU for the samples: "
          f"{(st.median(writer[FINE]) - st.median(writer[COARSE])) / 9000 * 1e3:.2f} us")
print(f"    the whole process's CPU (user + system): {(fine - coarse) / 9000 * 1e6:.2f} us")
# The same two differences less exposed to slow minutes (other load stretching
# some repeats): the median of the
# differences of the repeats run one after the other (a slow minute
# stretches both), and the fastest repeat of each grid.
paired = lambda a, b: st.median(x - y for x, y in zip(a, b)) / 9000 * 1e3
fastest = lambda a, b: (min(a) - min(b)) / 9000 * 1e3
print(f"    the run phase's wall time, paired repeats: {paired(phases[FINE]['run'], phases[COARSE]['run']):.2f} us; "
      f"fastest repeats: {fastest(phases[FINE]['run'], phases[COARSE]['run']):.2f} us")
if writer[FINE] and writer[COARSE]:
    print(f"    the run's thread's CPU time, paired repeats: {paired(runner[FINE], runner[COARSE]):.2f} us; "
          f"fastest repeats: {fastest(runner[FINE], runner[COARSE]):.2f} us")
# The slope over four grids (least squares through the medians of each: less
# exposed to one noisy grid than a difference of two), and with the process
# on one vCPU. There its threads take turns, so the run's thread's CPU time is
# its own work only: what BM_StreamedPaperRun measures in-process. With two
# vCPUs the HDF5 loader runs beside the run and costs it a fixed time the
# slope leaves out (part of it: each change of the process's mappings by the
# loader, 38 mprotect and 1 munmap, flushes the run's CPU's TLB:
# BM_RightHandSideBesideRemaps).
def slope(values):
    """us per sample: least squares of the run thread's CPU [ms] on the sample count
    (paper.yaml's 10 s on a g ms grid: 10,000 / g + 1 samples)."""
    n = [10000 // g + 1 for g in GRIDS]
    mn, mv = st.mean(n), st.mean(values)
    return sum((a - mn) * (b - mv) for a, b in zip(n, values)) / sum((a - mn) ** 2 for a in n) * 1e3


if writer[FINE] and writer[COARSE]:
    series = [("two vCPUs", [grid_case(g) for g in GRIDS])]
    if ONE is not None:
        series.append((f"the process on one vCPU (CPU {ONE})", [grid_case(g, True) for g in GRIDS]))
    for label, names in series:
        med = [st.median(runner[k]) for k in names]
        print(f"    the run's thread's CPU time, slope over the {', '.join(map(str, GRIDS))} ms grids, "
              f"{label}: {slope(med):.2f} us (medians; fastest repeats: "
              f"{slope([min(runner[k]) for k in names]):.2f} us; run phase "
              + ", ".join(f"{m:.1f}" for m in med) + " ms CPU)")
# What the kernel alone charges for the 9,000 samples' bytes: a new process
# writes as many bytes as the 1 ms grid's file has more than the 10 ms grid's
# into a new file beside them, in 16 KiB writes (one variable's chunk of 2,048
# samples), and times its own CPU (user + system) from open to close. Any
# writer of that file pays it; it is part of the per-sample figure above.
extra = sizes[FINE] - sizes[COARSE]
scratch = os.path.join(os.path.dirname(out), "bytes.bin")
print(f"    of which the kernel's copy of those samples' {extra / 9000:.0f} bytes each into the page cache "
      f"(a plain write of the same {extra / 1e6:.1f} MB, median of 5): "
      f"{st.median(write_cost(extra, scratch) for _ in range(5)) / 9000 * 1e6:.2f} us")
