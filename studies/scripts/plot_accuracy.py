#!/usr/bin/env python3
"""Figures of `mobman accuracy`: reads work_precision.csv, timing.csv,
rotor_models.csv, inductance_sweep.csv, error_history.csv and events.csv from the run directory given as the
only argument and writes work_precision.png, inductance_sweep.png and error_history.png there."""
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
    # The other rotor models (rotor_models.csv): their difference from the
    # reference is the model's (with the rotor bodies against the gyrostat,
    # the same dynamics, the integrations'), a floor no tolerance goes below.
    timing = rows(os.path.join(run, "timing.csv"))
    own = {r["rotor_model"] for r in timing if r["kind"] == "sweep"}
    rm_path = os.path.join(run, "rotor_models.csv")
    if os.path.exists(rm_path):
        labelled = set()
        markers = {}  # one marker per compared model: x, +, triangle
        for r in rows(rm_path):
            e = num(r["error"])
            model = r["rotor_model"]
            if model in own or not (math.isfinite(e) and e > 0):
                continue
            marker = markers.setdefault(model, ["kx", "k+", "k^"][len(markers) % 3])
            label = None if model in labelled else f"rotor model {model} (its difference from the reference)"
            labelled.add(model)
            ax[0].loglog([num(r["rhs_evals"])], [e], marker, markersize=9, label=label)
            ax[0].annotate(f"{r['integrator']} {r['tolerance']}", (num(r["rhs_evals"]), e),
                           fontsize=7, xytext=(0, -12), textcoords="offset points", ha="center")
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
    plot_error_history(run)


def plot_error_history(run):
    """error_history.png: each adaptive integrator's error along the run,
    one line per tolerance (where an error is born), and the kinks the
    reference located (events.csv: stops, saturation) as vertical lines."""
    path = os.path.join(run, "error_history.csv")
    if not os.path.exists(path):
        return
    events_path = os.path.join(run, "events.csv")
    kinks = []
    if os.path.exists(events_path):
        kinks = [(num(r["t"]), r["kind"]) for r in rows(events_path)
                 if r["scenario"] == "own" and r["run"] == "reference" and r["restarted"] == "true"]
    hist = [r for r in rows(path) if r["tolerance"] != ""]
    methods = sorted({r["integrator"] for r in hist})
    if not methods:
        return
    fig, axes = plt.subplots(len(methods), 1, figsize=(10, 3.2 * len(methods)), squeeze=False)
    for ax, m in zip(axes[:, 0], methods):
        tols = sorted({r["tolerance"] for r in hist if r["integrator"] == m}, key=num, reverse=True)
        for tol in tols:
            pts = [(num(r["t"]), num(r["error"])) for r in hist
                   if r["integrator"] == m and r["tolerance"] == tol]
            pts = [(t, max(e, 1e-16)) for t, e in pts if math.isfinite(e)]
            if pts:
                ax.semilogy([p[0] for p in pts], [p[1] for p in pts], label=f"rtol {tol}")
        colours = {"joint_stop": "tab:red", "stop_damping": "tab:purple",
                   "voltage_saturation": "tab:grey"}
        for kind in sorted({k for _, k in kinks}):
            for i, t in enumerate(t for t, k in kinks if k == kind):
                ax.axvline(t, color=colours.get(kind, "k"), lw=0.6, ls=":",
                           label=f"reference: {kind}" if i == 0 else None)
        ax.set(xlabel="t [s]", ylabel="error (relative)", title=f"{m}: global error along the run")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    save(fig, os.path.join(run, "error_history.png"))


if __name__ == "__main__":
    main()
