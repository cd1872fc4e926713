#!/usr/bin/python3
"""Runs the paper's navigation experiment (the shipped Section 5 scenario)
through the Python module and plots the platform's path over the known map.

Usage: PYTHONPATH=<dir of the mobman module> /usr/bin/python3 navigate_plot.py [OUT.png] [T_MAX]
  OUT.png  the figure to write (default navigate.png; an existing file is not
           overwritten)
  T_MAX    simulated seconds (default: the scenario's, until the goal)
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import mobman  # noqa: E402


def main(argv):
    out = argv[1] if len(argv) > 1 else "navigate.png"
    try:
        t_max = float(argv[2]) if len(argv) > 2 else -1.0
    except ValueError:
        print(f"navigate_plot: T_MAX '{argv[2]}' is not a number of seconds", file=sys.stderr)
        return 2
    if os.path.exists(out):
        print(f"navigate_plot: '{out}' exists; not overwritten", file=sys.stderr)
        return 2
    run = mobman.run_navigation(t_max=t_max)
    s = run["summary"]
    col = {name: i for i, name in enumerate(run["columns"])}
    traj = run["trajectory"]

    fig, ax = plt.subplots(figsize=(9, 4.5))
    scenario = run["scenario"]
    for o in scenario["world"]["obstacles"]:
        ax.add_patch(plt.Polygon(o["polygon"], closed=True, color="0.6"))
    x0, y0, x1, y1 = scenario["world"]["bounds"]
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.plot(traj[:, col["x"]], traj[:, col["y"]], lw=1.5, label="platform (P0)")
    for name, pose in scenario["roadmap"]["labels"].items():
        ax.plot(pose[0], pose[1], "k.")
        ax.annotate(name, (pose[0], pose[1]), textcoords="offset points", xytext=(4, 4))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{s['status']} at t = {s['time_simulated']:.1f} s, path {s['path_length']:.2f} m, "
                 f"{s['collisions']} collisions")
    ax.legend(loc="best")
    fig.savefig(out, dpi=120)
    passed = sum(1 for c in s["paper_checks"].values() if c.get("pass"))
    print(f"navigate_plot: {s['status']}, {len(traj)} samples, paper checks {passed} of "
          f"{len(s['paper_checks'])} pass, figure {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
