#!/usr/bin/env python3
"""Two builds side by side: the measurement a speed mechanism must pass to stay
(docs/benchmarks.md: it earns >= 5 % on one of these, or it goes).

    ab.py OLD_BUILD NEW_BUILD [--rounds N] [--what paper,slip,study] [--study-runs N]

OLD_BUILD and NEW_BUILD are build folders (each with bin/torsim and, for
`paper`, bin/torsim_bench: `cmake --build B --target torsim_bench`). Rounds
alternate old, new, old, new, ... so that the machine's drift falls on both:

  paper  BM_PaperRun/radau5_rtol_1em6 (the paper run in process, radau5 at
         rtol 1e-6, samples kept): the median of 5 repetitions a round;
  slip   BM_SlipRampsRun/radau5_rtol_1em6 (a whole slipping run: paper-ramps,
         elasto-plastic, mu = 1), the same way;
  study  the 1,000-run study of bench/study_bench_1000.sh (paper-ramps, 10 s
         runs, 10 ms grid, radau5 1e-6, default output) on 2 workers: its wall
         time (--study-runs makes it smaller for a quick look).

Prints each round and, per measurement, the medians and new/old − 1."""
import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

SRC = pathlib.Path(__file__).resolve().parent.parent


def paper(build, name="BM_PaperRun/radau5_rtol_1em6"):
    out = subprocess.run(
        [str(pathlib.Path(build) / "bin/torsim_bench"), f"--benchmark_filter=^{name}$",
         "--benchmark_repetitions=5", "--benchmark_format=json", "--benchmark_report_aggregates_only=true"],
        check=True, capture_output=True, text=True).stdout
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            scale = {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}[b["time_unit"]]
            return b["real_time"] * scale * 1e3  # ms
    raise RuntimeError("no median in the benchmark's output")


def study(build, work, runs):
    spec = work / "s.yaml"
    spec.write_text(f"""base: {SRC}/configs/paper-ramps.yaml
set:
  output.dt: 0.01
  integrator: {{plugin: radau5, params: {{rtol: 1.0e-6, atol: 1.0e-9}}}}
axes:
  - {{key: contact.torsion.params.k_omega, logspace: [1, 3, {runs}]}}
""")
    out = work / "s.h5"
    out.unlink(missing_ok=True)
    t0 = time.perf_counter()
    subprocess.run([str(pathlib.Path(build) / "bin/torsim"), "study", str(spec), "-o", str(out), "--jobs", "2",
                    "-q"], check=True, capture_output=True)
    return (time.perf_counter() - t0) * 1e3  # ms


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--what", default="paper,study")
    ap.add_argument("--study-runs", type=int, default=1000)
    a = ap.parse_args()
    what = a.what.split(",")
    res = {(w, b): [] for w in what for b in ("old", "new")}
    with tempfile.TemporaryDirectory() as d:
        work = pathlib.Path(d)
        for r in range(a.rounds):
            for label, build in (("old", a.old), ("new", a.new)) if r % 2 == 0 else (("new", a.new), ("old", a.old)):
                for w in what:
                    v = (paper(build) if w == "paper" else
                         paper(build, "BM_SlipRampsRun/radau5_rtol_1em6") if w == "slip" else
                         study(build, work, a.study_runs))
                    res[(w, label)].append(v)
                    print(f"round {r + 1} {w:5s} {label}: {v:9.2f} ms", flush=True)
    for w in what:
        o, n = statistics.median(res[(w, "old")]), statistics.median(res[(w, "new")])
        print(f"{w:5s}: old {o:9.2f} ms  new {n:9.2f} ms  new/old - 1 = {100 * (n / o - 1):+.1f} %  "
              f"(old {min(res[(w, 'old')]):.2f}-{max(res[(w, 'old')]):.2f}, "
              f"new {min(res[(w, 'new')]):.2f}-{max(res[(w, 'new')]):.2f})")


if __name__ == "__main__":
    sys.exit(main())
