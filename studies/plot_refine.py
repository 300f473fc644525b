#!/usr/bin/env python3
"""The map of a combine: refine study: every run at its point, coloured by its
class (the refine.classify it was classified by), sized by its round, and the
boundary the refinement found (its finest cells' centres). Two axes: one
plot; three: the boundary in 3-D and the runs' projection on the first two.

usage: plot_refine.py STUDY.h5 OUT.png
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import torsim  # noqa: E402

study, out = sys.argv[1:3]
ds = torsim.open(study)
if "boundary_point" not in ds:
    sys.exit(f"{study} is not a combine: refine study (no boundary_point)")
keys = ds.attrs["refine_axes"].split("\n")
x = np.stack([ds[k].values for k in keys], axis=1)
cls = ds.refine_class.values.astype(int)
rnd = ds.refine_round.values.astype(int)
b = ds.boundary_point.values
res = ds.refine_resolution.values
label = ds.attrs["refine_classify"]
fig = plt.figure(figsize=(6.4, 5.2))
if len(keys) == 2:
    ax = fig.add_subplot(111)
    names = ("ok", "not ok") if label == "status" else (f"{label}: no", f"{label}: yes")
    for c, colour, name in ((0, "#4a78c2", names[0]), (1, "#d23c3c", names[1])):
        m = cls == c
        ax.scatter(x[m, 0], x[m, 1], s=4 + 14 / (1 + rnd[m]), c=colour, label=name, alpha=0.7, lw=0)
    ax.scatter(b[:, 0], b[:, 1], s=6, c="k", marker="s", label="boundary (finest cells)")
    ax.set_xlabel(keys[0])
    ax.set_ylabel(keys[1])
    log = [ds[k].values.min() > 0 and ds[k].values.max() / ds[k].values.min() > 10 for k in keys]
    if log[0]:
        ax.set_xscale("log")
    if log[1]:
        ax.set_yscale("log")
    spans = [np.ptp(x[:, 0]), np.ptp(x[:, 1])]
    if not any(log) and max(spans) < 3 * min(spans):
        ax.set_aspect("equal")
else:
    # Three axes: the boundary's cells seen along each axis in turn, coloured
    # by the axis looked along (a log colour scale on a log axis).
    from matplotlib.colors import LogNorm, Normalize  # noqa: PLC0415
    fig.set_size_inches(13, 4.4)
    log = [ds[k].values.min() > 0 and ds[k].values.max() / ds[k].values.min() > 10 for k in keys]
    for p, (i, j, c) in enumerate(((0, 1, 2), (0, 2, 1), (1, 2, 0))):
        ax = fig.add_subplot(1, 3, p + 1)
        norm = (LogNorm if log[c] else Normalize)(x[:, c].min(), x[:, c].max())
        sc = ax.scatter(b[:, i], b[:, j], s=5, c=b[:, c], cmap="viridis", norm=norm, lw=0)
        fig.colorbar(sc, ax=ax, label=keys[c])
        ax.set_xlabel(keys[i])
        ax.set_ylabel(keys[j])
        if log[i]:
            ax.set_xscale("log")
        if log[j]:
            ax.set_yscale("log")
        ax.set_title(f"the boundary's cells along {keys[c]}", fontsize=8)
    fig.suptitle(f"{study}: {ds.sizes['run']} runs in {ds.attrs['refine_rounds']} rounds "
                 f"({100 * ds.sizes['run'] / ds.attrs['refine_grid_runs']:.0f} % of the grid), "
                 f"boundary resolution " + ", ".join(f"{r:.3g}" for r in res), fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"{out}: {ds.sizes['run']} runs, {len(b)} boundary cells")
    sys.exit(0)
print(f"{out}: {ds.sizes['run']} runs, {len(b)} boundary cells")
