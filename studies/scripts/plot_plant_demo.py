#!/usr/bin/env python3
"""Figure of `mobman plant-demo`: reads fall.csv and step.csv from the run
directory given as the only argument and writes plant_demo.png there."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from plot_common import save  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, data = rows[0], rows[1:]
    return {h: [float(r[i]) for r in data] for i, h in enumerate(head)}


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_plant_demo.py RUN_DIR")
    run = sys.argv[1]
    fall = read(os.path.join(run, "fall.csv"))
    step = read(os.path.join(run, "step.csv"))
    joints = [h[2:] for h in fall if h.startswith("q_")]
    motors = [h[2:] for h in fall if h.startswith("i_")]

    fig, ax = plt.subplots(2, 3, figsize=(15, 8))
    for j in joints:
        ax[0, 0].plot(fall["t"], fall["q_" + j], label=j)
        ax[0, 1].plot(fall["t"], fall["i_" + j], label=j)
    ax[0, 0].set(title="Fall against back-EMF (0 V): joint angles", xlabel="t [s]", ylabel="q [rad]")
    ax[0, 1].set(title="Fall: braking currents", xlabel="t [s]", ylabel="I [A]")
    ax[0, 2].plot(fall["t"], fall["energy_total"], label="total (mechanical + magnetic)")
    ax[0, 2].set(title="Fall: energy (dissipated by r and friction)", xlabel="t [s]", ylabel="E [J]")
    ax2 = ax[0, 2].twinx()
    ax2.plot(fall["t"], fall["stability_margin"], "C3--", label="stability margin")
    ax2.set_ylabel("ZMP margin [m]")

    t_ms = [1e3 * t for t in step["t"]]
    n = sum(1 for t in step["t"] if t <= 3e-3)
    for m in motors:
        ax[1, 0].plot(t_ms[:n], step["i_" + m][:n], label=m)
        ax[1, 1].plot(step["t"], step["i_" + m], label=m)
    ax[1, 0].set(title="Voltage step: current rise (L/r ~ 0.2 ms)", xlabel="t [ms]", ylabel="I [A]")
    ax[1, 1].set(title="Voltage step: currents (back-EMF as speed builds)", xlabel="t [s]", ylabel="I [A]")
    for j in joints:
        ax[1, 2].plot(step["t"], step["dq_" + j], label=j)
    ax[1, 2].plot(step["t"], step["v"], "k--", label="platform v [m/s]")
    ax[1, 2].set(title="Voltage step: joint speeds", xlabel="t [s]", ylabel="qdot [rad/s]")
    for a in ax.flat:
        a.grid(True, alpha=0.3)
    ax[0, 0].legend(fontsize=8)
    ax[1, 0].legend(fontsize=7)
    ax[1, 2].legend(fontsize=7)
    fig.tight_layout()
    out = os.path.join(run, "plant_demo.png")
    save(fig, out)


if __name__ == "__main__":
    main()
