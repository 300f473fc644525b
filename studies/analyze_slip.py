#!/usr/bin/env python3
"""The slip study (studies/slip.yaml): friction utilization over time, the
strain potential with and without slip, and where the grasp is lost.

usage: /usr/bin/python3 studies/analyze_slip.py results/slip.h5 [-o OUTDIR]

Writes OUTDIR/slip_utilization.png, slip_strain.png, slip_grasp.png and
prints one line per run (model, schedule, k_omega, mu, status, mu needed,
time above the limit surface, strain potential maxima).
"""
import os

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from torsim_study import arguments, open_study  # noqa: E402


def main():
    a = arguments(__doc__)
    ds, df = open_study(a.study)
    df["model"] = df["contact.tangential.plugin"]
    df["schedule"] = ["ramps" if "ramp" in s else "steps" for s in df["task.schedule"]]
    df["mu"] = df["contact.friction.mu"]
    df["k_omega"] = df["contact.torsion.params.k_omega"]
    mus = sorted(df["mu"].unique())
    kws = sorted(df["k_omega"].unique())
    t = ds["time"].values

    def run(model, schedule, kw, mu):
        sel = df[(df.model == model) & (df.schedule == schedule) & (df.k_omega == kw) &
                 (df.mu == mu)]
        return ds.isel(run=int(sel.index[0])), sel.iloc[0]

    # 1. utilization over time at the paper's k_omega
    fig, ax = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for k, schedule in enumerate(["steps", "ramps"]):
        r, _ = run("rolling", schedule, 100.0, 1.0)
        ax[k].semilogy(t, r.friction_utilization.max("finger"), "k", lw=1.2,
                       label="rolling (demand at $\\mu$ = 1)")
        for mu in mus:
            r, row = run("elasto-plastic", schedule, 100.0, mu)
            ax[k].semilogy(t, r.friction_utilization.max("finger"), lw=0.8,
                           label=f"slipping, $\\mu$ = {mu:g}" +
                           ("" if row.status == 0 else f" (lost at {row.status_time:.2f} s)"))
        ax[k].axhline(1, color="k", ls=":", lw=0.8)
        ax[k].set_ylabel(f"max$_i$ $s_i$ ({schedule})")
        ax[k].grid(alpha=0.3)
        ax[k].legend(fontsize=7, ncol=2)
    ax[0].set_title(r"limit-surface utilization, $k_\omega$ = 100 (area-scaled)")
    ax[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(a.outdir, "slip_utilization.png"), dpi=110)
    plt.close(fig)

    # 2. strain potential with and without slip (ramps: every run keeps its grasp)
    fig, ax = plt.subplots(len(kws), 1, figsize=(8, 9), sharex=True)
    for k, kw in enumerate(kws):
        r, _ = run("rolling", "ramps", kw, 1.0)
        ax[k].plot(t, 1e3 * r.strain_potential.sum("finger"), "k", lw=1.2, label="rolling")
        for mu in mus:
            r, _ = run("elasto-plastic", "ramps", kw, mu)
            ax[k].plot(t, 1e3 * r.strain_potential.sum("finger"), lw=0.8,
                       label=f"slipping, $\\mu$ = {mu:g}")
        ax[k].set_ylabel(f"$\\Sigma K_{{\\omega i}}$ [mJ], $k_\\omega$ = {kw:g}")
        ax[k].grid(alpha=0.3)
    ax[0].legend(fontsize=7, ncol=3)
    ax[0].set_title("strain potential with and without slip (0.1 s ramps)")
    ax[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(a.outdir, "slip_strain.png"), dpi=110)
    plt.close(fig)

    # 3. where the grasp is lost: time the slipping run kept the grasp
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    for k, schedule in enumerate(["steps", "ramps"]):
        held = np.zeros((len(kws), len(mus)))
        for i, kw in enumerate(kws):
            for j, mu in enumerate(mus):
                _, row = run("elasto-plastic", schedule, kw, mu)
                held[i, j] = row.status_time if row.status != 0 else 10.0
        im = ax[k].imshow(held, origin="lower", cmap="RdYlGn", vmin=0, vmax=10, aspect="auto")
        for i in range(len(kws)):
            for j in range(len(mus)):
                ax[k].text(j, i, f"{held[i, j]:.2f}" if held[i, j] < 10 else "held",
                           ha="center", va="center", fontsize=8)
        ax[k].set_xticks(range(len(mus)), [f"{m:g}" for m in mus])
        ax[k].set_yticks(range(len(kws)), [f"{w:g}" for w in kws])
        ax[k].set_xlabel(r"$\mu$")
        ax[k].set_title(f"slipping patch, {schedule}")
    ax[0].set_ylabel(r"$k_\omega$")
    fig.colorbar(im, ax=ax, label="grasp kept until [s]")
    fig.savefig(os.path.join(a.outdir, "slip_grasp.png"), dpi=110)
    plt.close(fig)

    df["K_max_mJ"] = 1e3 * np.maximum(df.strain_max_1, df.strain_max_2)
    df["K_final_mJ"] = 1e3 * (df.strain_final_1 + df.strain_final_2)
    df["time_above"] = np.maximum(df.time_above_limit_1, df.time_above_limit_2)
    cols = ["model", "schedule", "k_omega", "mu", "status", "status_time", "mu_needed_max",
            "time_above", "K_max_mJ", "K_final_mJ"]
    print(df[cols].sort_values(["model", "schedule", "k_omega", "mu"]).to_string(
        index=False, float_format=lambda v: f"{v:.4g}"))
    print(f"wrote {a.outdir}/slip_utilization.png, slip_strain.png, slip_grasp.png")


if __name__ == "__main__":
    main()
