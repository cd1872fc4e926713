#!/usr/bin/env python3
"""Figure of `mobman plan`: reads config.json, roadmap.json, nodes.csv,
path.csv (and trajectory.csv and events.csv when present) from the run
directory given as the only argument and writes plan.png there: the
roadmap, the obstacles, the node path, the smoothed Reeds-Shepp path and
the driven trajectory."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from plot_common import num, rows, save  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_plan.py RUN_DIR")
    run = sys.argv[1]
    with open(os.path.join(run, "config.json")) as f:
        world = json.load(f)["scenario"]["world"]
    with open(os.path.join(run, "roadmap.json")) as f:
        roadmap = json.load(f)
    fig, ax = plt.subplots(figsize=(10, 6.5))
    x0, y0, x1, y1 = world["bounds"]
    ax.add_patch(Polygon([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], fill=False, lw=2))
    for o in world["obstacles"]:
        if "polygon" in o:
            ax.add_patch(Polygon(o["polygon"], color="0.35"))
        else:
            ax.add_patch(Circle(o["disc"]["center"], o["disc"]["radius"], color="0.35"))
    for m in world["moving"]:
        xs = [w[1] for w in m["waypoints"]]
        ys = [w[2] for w in m["waypoints"]]
        ax.plot(xs, ys, "r:", lw=1)
        last = m["waypoints"][-1]
        if m["footprint"]:
            ax.add_patch(Polygon([[last[1] + p[0], last[2] + p[1]] for p in m["footprint"]],
                                 color="r", alpha=0.35, label="moving: " + m["name"]))
        else:
            ax.add_patch(Circle((last[1], last[2]), m["radius"], color="r", alpha=0.35,
                                label="moving: " + m["name"]))
    nodes = roadmap["nodes"]
    for a, b, _, blocked in roadmap["edges"]:
        pa, pb = nodes[a]["pose"], nodes[b]["pose"]
        ax.plot([pa[0], pb[0]], [pa[1], pb[1]], color="r" if blocked else "0.8", lw=0.3)
    ax.plot([n["pose"][0] for n in nodes], [n["pose"][1] for n in nodes], ".", color="0.6", ms=2)
    for n in nodes:
        if n["label"]:
            ax.plot(n["pose"][0], n["pose"][1], "ks", ms=5)
            ax.annotate(n["label"], n["pose"][:2], xytext=(4, 4), textcoords="offset points")
    path = rows(os.path.join(run, "path.csv"))
    if path:
        ax.plot([num(r["x"]) for r in path], [num(r["y"]) for r in path], "b-", lw=1.5,
                label="smoothed Reeds-Shepp path")
    route = rows(os.path.join(run, "nodes.csv"))
    if route:
        ax.plot([num(r["x"]) for r in route], [num(r["y"]) for r in route], "o--", color="tab:orange",
                ms=4, lw=0.8, label="roadmap route")
    traj_path = os.path.join(run, "trajectory.csv")
    if os.path.exists(traj_path):
        traj = rows(traj_path)
        ax.plot([num(r["x"]) for r in traj], [num(r["y"]) for r in traj], "g-", lw=1,
                label="driven (kinematic platform)")
    ax.set_aspect("equal")
    ax.set_xlim(x0 - 0.2, x1 + 0.2)
    ax.set_ylim(y0 - 0.2, y1 + 0.2)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Roadmap (%d nodes), obstacles and path" % len(nodes))
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    save(fig, os.path.join(run, "plan.png"))


if __name__ == "__main__":
    main()
