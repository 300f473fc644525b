#!/usr/bin/env python3
"""Drift of the torsional strain (studies/drift.yaml): heatmaps and curves,
checked against the first-order predictions of docs/model.md §7 (the rolling
contact), and what the slipping, bounded patch keeps of it (docs/model.md §8).

usage: /usr/bin/python3 studies/analyze_drift.py results/drift.h5 [-o OUTDIR]
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from torsim_study import arguments, open_study  # noqa: E402
import numpy as np  # noqa: E402

R_TIP = 0.015  # fingertip radius r [m]
DR0 = np.sqrt(0.5 / 2.0e5)  # equilibrium penetration at f_d [m]


def summary(path):
    ds, df = open_study(path)
    df["dbeta"] = (df.beta_2 - df.beta_1).round(3)
    df["schedule"] = ["one-way" if s.count("t:") == 1 else "oscillating" for s in df["task.schedule"]]
    df["model"] = df["contact.torsion.plugin"]
    df["contact"] = df["contact.tangential.plugin"] if "contact.tangential.plugin" in df else "rolling"
    df["k_omega"] = df["contact.torsion.params.k_omega"]
    df["strain_final"] = df.strain_final_1 + df.strain_final_2
    df["strain_max"] = df.strain_max_1 + df.strain_max_2
    return ds, df


def compare_contacts(df):
    """Final strain energy with the rolling contact and the bounded slipping patch."""
    if "elasto-plastic" not in set(df.contact):
        return
    print("final sum K_omega [mJ], rolling -> slipping patch (mu = 1), and the patch's slip totals")
    keys = ["model", "schedule", "k_omega", "dbeta"]
    roll = df[df.contact == "rolling"].set_index(keys)
    slip = df[df.contact == "elasto-plastic"].set_index(keys)
    for k in sorted(roll.index):
        if k[3] not in (0.0, 0.2):
            continue
        r, s = roll.loc[k], slip.loc[k]
        print(f"  {k[0]:9} {k[1]:11} k_omega {k[2]:6g} dbeta {k[3]:.2f}: "
              f"{r.strain_final * 1e3:9.4f} -> {s.strain_final * 1e3:8.4f} ({100 * s.strain_final / r.strain_final:5.1f} %)"
              f"  status {int(s.status)}, sliding {s.sliding_time_1 + s.sliding_time_2:5.2f} s,"
              f" tilting {s.tilting_time_1 + s.tilting_time_2:5.2f} s, slips {int(s.slips_1 + s.slips_2)}")


def main():
    a = arguments(__doc__)
    ds, all_runs = summary(a.study)
    print(f"{len(all_runs)} runs, status: {all_runs.status.value_counts().to_dict()} (0 = ok)")
    compare_contacts(all_runs)
    df = all_runs[all_runs.contact == "rolling"]  # the §7 checks and figures: the paper's contact

    # Heatmaps: final strain energy against asymmetry and k_omega, one-way turning.
    models = sorted(df.model.unique())
    fig, axes = plt.subplots(1, len(models), figsize=(5 * len(models), 4))
    for ax, m in zip(np.atleast_1d(axes), models):
        sub = df[(df.model == m) & (df.schedule == "one-way")]
        piv = sub.pivot_table(index="k_omega", columns="dbeta", values="strain_final")
        im = ax.imshow(np.log10(piv.values + 1e-12), origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(piv.columns)), [f"{c:.2f}" for c in piv.columns])
        ax.set_yticks(range(len(piv.index)), [f"{i:g}" for i in piv.index])
        ax.set_xlabel(r"$\beta_2-\beta_1$ [rad]")
        ax.set_ylabel(r"$k_\omega$ (area-scaled coefficient)")
        ax.set_title(f"{m}: log10 strain energy after 1 turn [J]")
        fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(os.path.join(a.outdir, "drift_heatmap.png"), dpi=110)
    plt.close(fig)

    # Curves: strain energy in time, k_omega = 100, each asymmetry, both schedules.
    fig, axes = plt.subplots(2, len(models), figsize=(5 * len(models), 6), sharex=True)
    t = ds["time"].values
    K = ds["strain_potential"].values.sum(axis=2)
    for j, m in enumerate(models):
        for i, sched in enumerate(["one-way", "oscillating"]):
            ax = axes[i, j]
            sub = df[(df.model == m) & (df.schedule == sched) & (np.isclose(df.k_omega, 100))]
            for run, row in sub.iterrows():
                ax.plot(t, K[int(np.where(ds["run"].values == run)[0][0])] * 1e3,
                        label=f"Δβ={row.dbeta:.2f}")
            ax.set_title(f"{m}, {sched}, k_ω = 100")
            ax.set_ylabel("strain energy [mJ]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(a.outdir, "drift_curves.png"), dpi=110)
    plt.close(fig)

    # docs/model.md §7 checks.
    rho = R_TIP - DR0
    for i in (1, 2):
        pred = rho * np.tan(df[f"beta_{i}"])
        err = (df[f"locus_radius_{i}"] - pred) / pred
        print(f"contact-locus radius, finger {i}: measured/predicted (r - dr) tan(beta) - 1: "
              f"median {np.nanmedian(err):+.3f}, range [{np.nanmin(err):+.3f}, {np.nanmax(err):+.3f}]")
    one = df[df.schedule == "one-way"]
    sym = one[(one.dbeta == 0) & (one.model == "paper")]
    print("paper model, one way, equal angles: |Omega_obj - Omega_q| after one turn = "
          f"{sym.strain_norm_final_1.mean():.4f} rad; 2 pi sin(beta) = "
          f"{2 * np.pi * np.sin(sym.beta_1.mean()):.4f} rad")
    print("spin-only, one way, k_omega = 10: final spin strain per finger against asymmetry")
    sp = one[(one.model == "spin-only") & np.isclose(one.k_omega, 10)].sort_values("dbeta")
    for _, r in sp.iterrows():
        mism = 2 * np.pi * R_TIP * abs(np.tan(r.beta_1) - np.tan(r.beta_2))
        print(f"  dbeta {r.dbeta:.2f}: strain {r.strain_norm_final_1:.4f}, {r.strain_norm_final_2:.4f} rad;"
              f" predicted rolling mismatch 2 pi r |tan b1 - tan b2| = {mism * 1e3:.2f} mm")
    osc = df[df.schedule == "oscillating"]
    print(f"oscillating torsion: final/max strain energy, largest ratio {np.nanmax(osc.strain_final / osc.strain_max):.2e}")
    print(f"wrote {a.outdir}/drift_heatmap.png and drift_curves.png")


if __name__ == "__main__":
    main()
