#!/usr/bin/env python3
"""The paper scenario across object shapes (studies/shapes.yaml): the contact
locus (the contact point's y, z in the object's frame) and the torsional
strain's drift on the cube, a box, a ball, a cylinder upright and lying, and
an ellipsoid.

usage: /usr/bin/python3 studies/analyze_shapes.py results/shapes.h5 [-o OUTDIR]
"""
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from torsim_study import arguments, open_study  # noqa: E402
import numpy as np  # noqa: E402


def shape_name(text):
    """'cube', 'box 48x36x60', 'sphere', ... from the object.shape value."""
    plugin = re.search(r"plugin: *([a-z-]+)", text).group(1)
    nums = [float(v) for v in re.findall(r"\b[a-z]+: *([0-9][0-9.e+-]*)", text)]
    if plugin == "cylinder" and re.search(r"axis: *y", text):
        return "lying cylinder"
    if plugin == "box":
        return "cube" if len(set(nums)) == 1 else "box " + "x".join(f"{1e3 * v:g}" for v in nums)
    return plugin


def main():
    a = arguments(__doc__)
    ds, df = open_study(a.study)
    df["shape"] = [shape_name(s) for s in df["object.shape"]]
    df["schedule"] = ["ramps" if "ramp" in s else "steps" for s in df["task.schedule"]]
    df["k_omega"] = df["contact.torsion.params.k_omega"]
    df["strain_final"] = df.strain_final_1 + df.strain_final_2
    df["strain_max"] = df.strain_max_1 + df.strain_max_2
    loc = ds["contact_locus"].values  # run, time, finger, (y, z)
    travel = np.nansum(np.linalg.norm(np.diff(loc, axis=1), axis=-1), axis=1)  # run, finger
    df["locus_travel"] = travel.sum(axis=1)
    df["locus_reach"] = np.nanmax(np.linalg.norm(loc - loc[:, :1], axis=-1), axis=(1, 2))
    print(f"{len(df)} runs, status: {df.status.value_counts().to_dict()} (0 = ok)")
    print("shape           schedule k_omega  final sum K_w [mJ]  max sum K_w [mJ]  locus travel [mm]"
          "  reach [mm]  locus radius 1/2 [mm]  |theta error| [rad]  mu needed")
    order = ["cube", "box 48x36x60", "sphere", "cylinder", "lying cylinder", "ellipsoid"]
    for sched in ("steps", "ramps"):
        for k in sorted(df.k_omega.unique()):
            for s in order:
                r = df[(df["shape"] == s) & (df.schedule == sched) & (df.k_omega == k)]
                if r.empty:
                    continue
                r = r.iloc[0]
                print(f"{s:15} {sched:8} {k:7g} {1e3 * r.strain_final:19.4f} {1e3 * r.strain_max:17.4f}"
                      f" {1e3 * r.locus_travel:18.2f} {1e3 * r.locus_reach:11.2f}"
                      f" {1e3 * r.locus_radius_1:10.2f} {1e3 * r.locus_radius_2:8.2f}"
                      f" {abs(r.final_error_attitude):20.2e} {r.mu_needed_max:10.3f}")

    # The contact loci (finger 1 and 2) at the paper's k_omega, one panel per schedule.
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8))
    for ax, sched in zip(axes, ("steps", "ramps")):
        for j, s in enumerate(order):
            r = df[(df["shape"] == s) & (df.schedule == sched) & (df.k_omega == 100)]
            if r.empty:
                continue
            i = int(r.index[0])
            for f, style in ((0, "-"), (1, "--")):
                y, z = 1e3 * loc[i, :, f, 0], 1e3 * loc[i, :, f, 1]
                ax.plot(y, z, style, color=f"C{j}", lw=1.2 if s != "cube" else 2.5,
                        label=f"{s}, finger {f + 1}")
        ax.set_title(f"contact locus, k_omega = 100, {sched}")
        ax.set_xlabel("y in the object's frame [mm]")
        ax.set_ylabel("z in the object's frame [mm]")
        ax.set_aspect("equal", adjustable="datalim")
    axes[1].legend(fontsize=7, loc="best")
    fig.tight_layout()
    out = os.path.join(a.outdir, "shapes_locus.png")
    fig.savefig(out, dpi=110)

    # The strain's drift: sum K_omega over time, steps, k_omega = 100.
    fig, ax = plt.subplots(figsize=(6.5, 4))
    t = ds["time"].values
    K = ds["strain_potential"].values.sum(axis=2)
    for s in order:
        r = df[(df["shape"] == s) & (df.schedule == "steps") & (df.k_omega == 100)]
        if not r.empty:
            ax.plot(t, 1e3 * K[int(r.index[0])], lw=1, label=s)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("sum K_omega [mJ]")
    ax.set_title("strain potential, the paper's steps, k_omega = 100")
    ax.legend(fontsize=8)
    fig.tight_layout()
    out2 = os.path.join(a.outdir, "shapes_strain.png")
    fig.savefig(out2, dpi=110)
    print("wrote", out, "and", out2)


if __name__ == "__main__":
    main()
