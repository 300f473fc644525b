#!/usr/bin/env python3
"""Each torsion model on the paper scenario (studies/models.yaml): one plot
comparing theta~, q_13, f_1, lambda_Y1 and K_omega, and a summary table.

usage: /usr/bin/python3 studies/analyze_models.py results/models.h5 [-o OUTDIR]
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from torsim_study import arguments, open_study  # noqa: E402


def main():
    a = arguments(__doc__)
    ds, _ = open_study(a.study)
    names = [s.split("plugin:")[1].strip(" }") for s in ds["contact.torsion"].values]
    fig, ax = plt.subplots(5, 1, figsize=(8, 12), sharex=True)
    t = ds["time"]
    for k, name in enumerate(names):
        r = ds.isel(run=k)
        ax[0].plot(t, r.virtual_attitude, label=name)
        ax[1].plot(t, r.q.sel(finger=1, joint=3), label=name)
        ax[2].plot(t, r.normal_force.sel(finger=1), label=name)
        ax[3].plot(t, r.rolling_force.sel(finger=1, dir="Y"), label=name)
        ax[4].plot(t, r.strain_potential.sum("finger") * 1e3, label=name)
    for a_, lab in zip(ax, [r"$\tilde\theta$ [rad]", r"$q_{13}$ [rad]", r"$f_1$ [N]",
                            r"$\lambda_{Y1}$ [N]", r"$K_{\omega 1}+K_{\omega 2}$ [mJ]"]):
        a_.set_ylabel(lab)
        a_.grid(alpha=0.3)
    ax[0].legend(fontsize=8, ncol=4)
    ax[-1].set_xlabel("time [s]")
    ax[0].set_title("torsion models on the paper scenario (0.1 s ramps)")
    fig.tight_layout()
    fig.savefig(os.path.join(a.outdir, "models_comparison.png"), dpi=110)
    df = open_study(a.study)[1]
    df.index = names
    last = ds.isel(time=-1)
    df["theta_err"] = (last.virtual_attitude - last.setpoint_attitude).values
    df["q13_err"] = (last.q.sel(finger=1, joint=3) - last.setpoint_torsion.sel(finger=1)).values
    df["f1"] = last.normal_force.sel(finger=1).values
    df["lambdaY1"] = last.rolling_force.sel(finger=1, dir="Y").values
    cols = ["status", "theta_err", "q13_err", "f1", "lambdaY1", "strain_max_1", "max_audit_residual",
            "integrator_steps", "wall_time"]
    print(df[cols].to_string(float_format=lambda v: f"{v:.3g}"))
    print(f"wrote {a.outdir}/models_comparison.png")


if __name__ == "__main__":
    main()
