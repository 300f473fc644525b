#!/usr/bin/env python3
"""Sobol indices of per-run metrics of a combine: sobol study file.

usage: sensitivity.py STUDY.h5 METRIC [METRIC ...] [--bootstrap B] [--confidence C]
  e.g. sensitivity.py results/sobol.h5 mu_needed_max max_strain_potential

Prints, per metric, each swept key's first-order index S1 and total index ST
with their bootstrap intervals (torsim.sensitivity: Saltelli 2010, Jansen 1999).
"""
import argparse

import torsim

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("study")
p.add_argument("metrics", nargs="+")
p.add_argument("--bootstrap", type=int, default=1000)
p.add_argument("--confidence", type=float, default=0.95)
a = p.parse_args()
ds = torsim.open(a.study)
for m in a.metrics:
    r = torsim.sensitivity(ds, m, bootstrap=a.bootstrap, confidence=a.confidence)
    print(f"{m}: {r.attrs['rows']} rows ({r.attrs['rows_dropped']} dropped: a run not ok), "
          f"{100 * a.confidence:.0f} % intervals")
    w = max(len(k) for k in r.key.values)
    print(f"  {'key':{w}s}  {'S1':>7s} {'interval':>17s}  {'ST':>7s} {'interval':>17s}")
    for i, k in enumerate(r.key.values):
        print(f"  {k:{w}s}  {r.S1.values[i]:7.3f} [{r.S1_low.values[i]:6.3f}, {r.S1_high.values[i]:6.3f}]"
              f"  {r.ST.values[i]:7.3f} [{r.ST_low.values[i]:6.3f}, {r.ST_high.values[i]:6.3f}]")
