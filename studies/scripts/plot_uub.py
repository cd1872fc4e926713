#!/usr/bin/env python3
"""Figures of `mobman uub`: reads series.csv, kd_sweep.csv, trials.csv,
negative_controls.csv and bounds.json from the run directory given as the
only argument and writes uub_error_vs_bound.png, uub_kd_sweep.png,
uub_controllers.png and uub_tight_bound.png there."""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from plot_common import num, rows, save  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_uub.py RUN_DIR")
    run = sys.argv[1]
    with open(os.path.join(run, "bounds.json")) as f:
        bound = num(json.load(f)["bound_a"])

    # ||a(t)|| of the sampled trials against the theorem's bound.
    series = rows(os.path.join(run, "series.csv"))
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for trial in sorted({r["trial"] for r in series}, key=float):
        rs = [r for r in series if r["trial"] == trial]
        ax.semilogy([num(r["t"]) for r in rs], [num(r["norm_a"]) for r in rs],
                    lw=0.8, label="trial %d" % int(float(trial)))
    if math.isfinite(bound):
        ax.axhline(bound, color="k", ls="--", label="UUB bound %.3g" % bound)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("||a(t)|| [rad/s]")
    ax.set_title("Filtered tracking error against the bound of the theorem")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    save(fig, os.path.join(run, "uub_error_vs_bound.png"))
    plt.close(fig)

    # K_D sweep: measured ultimate error and the bound, both against K_D.
    sweep = rows(os.path.join(run, "kd_sweep.csv"))
    kd = [num(r["kd"]) for r in sweep]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    if not kd:
        ax.text(0.5, 0.5, "no K_D sweep in this run", ha="center", va="center")
    ax.loglog(kd, [num(r["bound"]) for r in sweep], "k--o", label="bound (theorem)")
    ax.loglog(kd, [num(r["ultimate_error_max"]) for r in sweep], "r-s",
              label="measured, max over trials")
    ax.loglog(kd, [num(r["ultimate_error_mean"]) for r in sweep], "b-^",
              label="measured, mean")
    ax.set_xlabel("K_D [N m s/rad]")
    ax.set_ylabel("ultimate ||a|| [rad/s]")
    ax.set_title("Ultimate error against K_D")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, os.path.join(run, "uub_kd_sweep.png"))
    plt.close(fig)

    # Tracking RMS per controller on the same trials.
    all_rows = rows(os.path.join(run, "trials.csv"))
    trials = [r for r in all_rows if r["subsystem"] == "arm_fixed_base"]
    names = []
    for r in trials:
        if r["controller"] not in names:
            names.append(r["controller"])
    data = [[num(r["rms_error"]) for r in trials
             if r["controller"] == n and r["status"] == "ok"] for n in names]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.boxplot(data, labels=names)
    ax.set_yscale("log")
    ax.set_ylabel("tracking RMS ||q_d - q|| [rad]")
    ax.set_title("Controllers on the same trials")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    save(fig, os.path.join(run, "uub_controllers.png"))
    plt.close(fig)

    # The tight bound: each trial's ultimate error in the energy metric
    # against its bound, per subsystem, and the negative controls.
    negative = rows(os.path.join(run, "negative_controls.csv"))
    fig, ax = plt.subplots(figsize=(7, 5))
    markers = {"arm_fixed_base": "o", "arm_on_platform": "s", "platform": "^"}
    top = 0.0
    for sub, marker in markers.items():
        rs = [r for r in all_rows if r["subsystem"] == sub and r["status"] == "ok"
              and math.isfinite(num(r["tight_bound"]))]
        if not rs:
            continue
        b = [num(r["tight_bound"]) for r in rs]
        e = [num(r["tight_error"]) for r in rs]
        top = max([top] + b + e)
        ax.scatter(b, e, marker=marker, s=18, label=sub)
    for name in sorted({r["negative_control"] for r in negative}):
        rs = [r for r in negative if r["negative_control"] == name and r["status"] == "ok"]
        b = [num(r["tight_bound"]) for r in rs]
        e = [num(r["tight_error"]) for r in rs]
        top = max([top] + b + e)
        ax.scatter(b, e, marker="x", s=30, label="negative control: " + name)
    if top > 0:
        ax.plot([0, top], [0, top], "k--", lw=0.8, label="error = bound")
        ax.plot([0, top], [0, 0.1 * top], "k:", lw=0.8, label="error = bound / 10")
    ax.set_xlabel("tight bound on sup ||x||_M after the transient")
    ax.set_ylabel("measured sup ||x||_M after the transient")
    ax.set_title("Tight bound per trial (below the dashed line: inside)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, os.path.join(run, "uub_tight_bound.png"))
    plt.close(fig)


if __name__ == "__main__":
    main()
