#!/usr/bin/env python3
"""PNG analogues of the paper's Fig. 4 and Fig. 5 from a torsim run file.

usage: /usr/bin/python3 studies/plot_run.py RUN.h5 [-o OUTDIR]

Writes OUTDIR/<run>_fig4.png (x~, theta~, q_i3 against their setpoints),
OUTDIR/<run>_fig5.png (f_i, lambda_Yi and lambda_Zi, K_omega_i) and
OUTDIR/<run>_friction.png (the friction demand: |F_t|/f, |M|/(f a), the
limit-surface utilization s_i against 1 for the run's mu, and the slip).
"""
import argparse
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def finish(fig, ax, title, path):
    """Grid and legend on every panel, the title on the first, saved and closed."""
    for x in ax:
        x.grid(alpha=0.3)
        x.legend(loc="best", fontsize=8, ncol=2)
    ax[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("-o", "--outdir", default=None)
    a = ap.parse_args()
    out = a.outdir or os.path.dirname(os.path.abspath(a.run))
    os.makedirs(out, exist_ok=True)
    stem = os.path.splitext(os.path.basename(a.run))[0]

    with h5py.File(a.run, "r") as f:
        t = f["time"][:]
        xv, xd = f["virtual_position"][:], f["setpoint_position"][:]
        th, thd = f["virtual_attitude"][:], f["setpoint_attitude"][:]
        q, q3d = f["q"][:], f["setpoint_torsion"][:]
        fn, fd = f["normal_force"][:], f["setpoint_grasp_force"][:]
        lam, K = f["rolling_force"][:], f["strain_potential"][:]
        status = f.attrs["status"]
        friction = {k: f[k][:] for k in ("tangential_ratio", "torsional_ratio",
                                         "friction_utilization", "slip_velocity",
                                         "spin_slip_rate") if k in f}
        cfg = f.attrs["config_yaml"]
        torsion = next((line.split(":")[1].strip() for line in f.attrs["config_yaml"].splitlines()
                        if line.strip().startswith("plugin:")), "")
    title = f"{stem} ({status})"

    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for k, lab in enumerate(["x", "y"]):
        ax[0].plot(t, xv[:, k] * 1e3, label=f"$\\tilde x_{lab}$")
        ax[0].plot(t, xd[:, k] * 1e3, "--", label=f"$x_{{d,{lab}}}$")
    ax[0].set_ylabel("virtual position [mm]")
    ax[1].plot(t, th, label=r"$\tilde\theta$")
    ax[1].plot(t, thd, "--", label=r"$\theta_d$")
    ax[1].set_ylabel("virtual attitude [rad]")
    for i in range(2):
        ax[2].plot(t, q[:, i, 2], label=f"$q_{{{i + 1}3}}$")
        ax[2].plot(t, q3d[:, i], "--", label=f"$q_{{{i + 1}3d}}$")
    ax[2].set_ylabel("torsion angle [rad]")
    ax[2].set_xlabel("time [s]")
    finish(fig, ax, "Fig. 4 analogue: " + title, os.path.join(out, f"{stem}_fig4.png"))

    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for i in range(2):
        ax[0].plot(t, fn[:, i], label=f"$f_{i + 1}$")
    ax[0].plot(t, fd, "k--", label="$f_d$")
    ax[0].set_ylabel("grasping force [N]")
    for i in range(2):
        ax[1].plot(t, lam[:, i, 0], label=f"$\\lambda_{{Y{i + 1}}}$")
        ax[1].plot(t, lam[:, i, 1], label=f"$\\lambda_{{Z{i + 1}}}$")
    ax[1].set_ylabel("rolling constraint force [N]")
    for i in range(2):
        ax[2].plot(t, K[:, i] * 1e3, label=f"$K_{{\\omega {i + 1}}}$")
    ax[2].set_ylabel("strain potential [mJ]")
    ax[2].set_xlabel("time [s]")
    finish(fig, ax, "Fig. 5 analogue: " + title, os.path.join(out, f"{stem}_fig5.png"))
    wrote = [f"{stem}_fig4.png", f"{stem}_fig5.png"]
    if friction:
        mu = next((line.split(":")[1].strip() for line in cfg.splitlines()
                   if line.strip().startswith("mu:")), "?")
        fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
        for i in range(2):
            ax[0].plot(t, friction["tangential_ratio"][:, i], label=f"$|F_{{t{i + 1}}}|/f_{i + 1}$")
            ax[0].plot(t, friction["torsional_ratio"][:, i], "--",
                       label=f"$|M_{i + 1}|/(f_{i + 1} a_{i + 1})$")
            ax[1].semilogy(t, friction["friction_utilization"][:, i], label=f"$s_{i + 1}$")
            slip = (abs(friction["slip_velocity"][:, i, 0]) + abs(friction["slip_velocity"][:, i, 1]))
            ax[2].plot(t, slip * 1e3, label=f"$|A_{i + 1} v|_1$ [mm/s]")
            ax[2].plot(t, friction["spin_slip_rate"][:, i], "--", label=f"$\sigma_{i + 1}$ [rad/s]")
        ax[0].set_ylabel("friction demand [1]")
        ax[1].axhline(1.0, color="k", lw=0.8, ls=":", label="limit surface")
        ax[1].set_ylabel(f"utilization at $\mu$ = {mu}")
        ax[2].set_ylabel("slip")
        ax[2].set_xlabel("time [s]")
        finish(fig, ax, "friction demand: " + title, os.path.join(out, f"{stem}_friction.png"))
        wrote.append(f"{stem}_friction.png")
    print(f"wrote {out}/" + ", ".join(wrote))


if __name__ == "__main__":
    main()
