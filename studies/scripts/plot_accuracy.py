#!/usr/bin/env python3
"""Figures of `mobman accuracy`: reads work_precision.csv, timing.csv and
inductance_sweep.csv from the run directory given as the only argument and
writes work_precision.png and inductance_sweep.png there."""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from plot_common import num, rows, save  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_accuracy.py RUN_DIR")
    run = sys.argv[1]
    wp = rows(os.path.join(run, "work_precision.csv"))
    # Wall times are in timing.csv (the machine's measurements), keyed by run.
    wall = {(r["integrator"], r["tolerance"], r["step"]): num(r["wall_s"])
            for r in rows(os.path.join(run, "timing.csv")) if r["kind"] == "sweep"}
    methods = sorted({r["integrator"] for r in wp})
    fig, ax = plt.subplots(1, 2, figsize=(13, 5))
    for m in methods:
        pts = [(num(r["error"]), num(r["rhs_evals"]), wall.get((r["integrator"], r["tolerance"], r["step"]), math.nan)) for r in wp
               if r["integrator"] == m and math.isfinite(num(r["error"])) and num(r["error"]) > 0]
        pts.sort(key=lambda p: p[1])
        if not pts:
            continue
        ax[0].loglog([p[1] for p in pts], [p[0] for p in pts], "o-", label=m)
        ax[1].loglog([max(p[2], 1e-6) for p in pts], [p[0] for p in pts], "o-", label=m)
    ax[0].set(xlabel="right-hand side evaluations", ylabel="global error (relative to reference)",
              title="Work-precision: error vs RHS evaluations")
    ax[1].set(xlabel="wall time [s]", ylabel="global error (relative)",
              title="Work-precision: error vs wall time")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    save(fig, os.path.join(run, "work_precision.png"))

    ls = rows(os.path.join(run, "inductance_sweep.csv"))
    fig, ax = plt.subplots(1, 2, figsize=(13, 5))
    for m in sorted({r["integrator"] for r in ls}):
        pts = [(num(r["inductance"]), num(r["rhs_evals"]), num(r["error"])) for r in ls
               if r["integrator"] == m]
        pts.sort()
        ok = [p for p in pts if math.isfinite(p[2])]
        ax[0].loglog([p[0] for p in pts], [max(p[1], 1) for p in pts], "o-", label=m)
        if ok:
            ax[1].loglog([p[0] for p in ok], [max(p[2], 1e-16) for p in ok], "o-", label=m)
    ax[0].set(xlabel="armature inductance L [H]", ylabel="RHS evaluations",
              title="Cost against L (smaller L: stiffer electrics)")
    ax[1].set(xlabel="armature inductance L [H]", ylabel="global error (relative)",
              title="Error against L (missing points: the run failed)")
    for a in ax:
        a.invert_xaxis()
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    save(fig, os.path.join(run, "inductance_sweep.png"))


if __name__ == "__main__":
    main()
