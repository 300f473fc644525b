#!/usr/bin/env python3
"""The smoke study (studies/smoke.yaml): grasp force and strain after 1 s
against k_omega for the two approach-angle pairs.

usage: /usr/bin/python3 studies/analyze_smoke.py results/smoke.h5 [-o OUTDIR]
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from torsim_study import arguments, open_study  # noqa: E402


def main():
    a = arguments(__doc__)
    ds, df = open_study(a.study)
    print(df[["contact.torsion.params.k_omega", "scenario.approach_angle", "status", "beta_1",
              "beta_2", "locus_radius_1", "locus_radius_2"]].to_string())
    fig, ax = plt.subplots(figsize=(6, 4))
    for beta, sub in df.groupby("scenario.approach_angle"):
        runs = sub.index.values
        f = ds.normal_force.sel(run=runs).isel(time=-1, finger=0)
        ax.semilogx(sub["contact.torsion.params.k_omega"], f, "o-", label=f"beta = {beta}")
    ax.set_xlabel(r"$k_\omega$ (area-scaled coefficient)")
    ax.set_ylabel(r"$f_1$ at 1 s [N]")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(a.outdir, "smoke.png"), dpi=110)
    print(f"wrote {a.outdir}/smoke.png")


if __name__ == "__main__":
    main()
