#!/usr/bin/env python3
"""Figures of `mobman navigate`: reads scene.json, trajectory.csv, events.csv
and summary.json from the run directory given as the only argument and
writes there the paper's Figs. 12-15 (fig12_top_view.png, fig13_pose.png,
fig14_velocity.png, fig15_arm_joints.png), stability_margin.png,
currents_voltages.png, tracking_errors.png, weight_norms.png and a top-view
animation of the run (top_view.gif)."""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from plot_common import num, rows, save, write_file, write_via_private_dir  # noqa: E402

ARM_KEYS = ("waist", "shoulder", "elbow", "wrist_pitch", "wrist_roll")


def transform(poly, x, y, th):
    c, s = math.cos(th), math.sin(th)
    return [[x + c * px - s * py, y + s * px + c * py] for px, py in poly]


def draw_world(ax, scene):
    x0, y0, x1, y1 = scene["bounds"]
    ax.add_patch(Polygon([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], fill=False, lw=2))
    for o in scene["obstacles"]:
        if "polygon" in o:
            ax.add_patch(Polygon(o["polygon"], color="0.35"))
        else:
            ax.add_patch(Circle(o["disc"]["center"], o["disc"]["radius"], color="0.35"))
    # Arm obstacles (3-D, overhead or at arm height): outlined, hatched.
    for k, o in enumerate(scene.get("arm_obstacles", [])):
        if "box" in o:
            (cx, cy, cz), (sx, sy, sz) = o["box"]["center"], o["box"]["size"]
            corners = [[-sx / 2, -sy / 2], [sx / 2, -sy / 2], [sx / 2, sy / 2], [-sx / 2, sy / 2]]
            poly = transform(corners, cx, cy, o["box"].get("yaw", 0.0))
            z = "z %.2f-%.2f m" % (cz - sz / 2, cz + sz / 2)
        else:
            c = o["cylinder"]
            poly = [[c["center"][0] + c["radius"] * math.cos(a * math.pi / 8),
                     c["center"][1] + c["radius"] * math.sin(a * math.pi / 8)] for a in range(16)]
            z = "z %.2f-%.2f m" % tuple(c["z"])
        ax.add_patch(Polygon(poly, fill=False, hatch="///", ec="tab:purple", lw=1,
                             label="arm obstacle" if k == 0 else None))
        ax.annotate("%s (%s)" % (o["name"], z), (poly[0][0], poly[0][1]), xytext=(2, -10),
                    textcoords="offset points", fontsize=7, color="tab:purple")
    for n in scene["roadmap_nodes"]:
        if n["label"]:
            ax.plot(n["pose"][0], n["pose"][1], "ks", ms=5)
            ax.annotate(n["label"], (n["pose"][0], n["pose"][1]), xytext=(4, 4),
                        textcoords="offset points", fontsize=11)
    ax.set_aspect("equal")
    ax.set_xlim(x0 - 0.2, x1 + 0.2)
    ax.set_ylim(y0 - 0.2, y1 + 0.2)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def moving_pose(m, t):
    poses = m["poses"]
    k = min(int(t / 0.5), len(poses) - 1)
    return poses[k]


def draw_moving(ax, m, pose, **kw):
    if m["footprint"]:
        ax.add_patch(Polygon(transform(m["footprint"], pose[1], pose[2], pose[3]), **kw))
    else:
        ax.add_patch(Circle((pose[1], pose[2]), m["radius"], **kw))


def col(tr, key):
    return [num(r[key]) for r in tr]


def shade_doorway(ax, checks):
    door = checks.get("slows_in_doorway", {})
    a, b = door.get("doorway_from"), door.get("doorway_to")
    if a is not None and b is not None:
        ax.axvspan(a, b, color="tab:orange", alpha=0.15, label="narrow passage")


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_navigate.py RUN_DIR")
    run = sys.argv[1]
    with open(os.path.join(run, "scene.json")) as f:
        scene = json.load(f)
    with open(os.path.join(run, "summary.json")) as f:
        summary = json.load(f)
    checks = summary.get("paper_checks", {})
    tr = rows(os.path.join(run, "trajectory.csv"))
    events = rows(os.path.join(run, "events.csv"))
    t = col(tr, "t")
    fp = scene["robot_footprint"]

    # Fig. 12: top view of the path, obstacles, nodes and the moving obstacle.
    fig, ax = plt.subplots(figsize=(10, 5.2))
    draw_world(ax, scene)
    for m in scene["moving"]:
        xs = [p[1] for p in m["poses"]]
        ys = [p[2] for p in m["poses"]]
        ax.plot(xs, ys, "r:", lw=1, label="moving obstacle's track")
        for p in m["poses"][:: max(1, len(m["poses"]) // 8)]:
            draw_moving(ax, m, p, color="tab:red", alpha=0.12)
        draw_moving(ax, m, m["poses"][-1], color="tab:red", alpha=0.45, label=m["name"])
    ax.plot(col(tr, "x"), col(tr, "y"), "b-", lw=1.3, label="platform path")
    for r in tr[:: max(1, len(tr) // 25)]:
        ax.add_patch(Polygon(transform(fp, num(r["x"]), num(r["y"]), num(r["theta"])),
                             fill=False, ec="tab:blue", lw=0.5, alpha=0.6))
    for e in events:
        if e["kind"] in ("band_separated", "return_to_node", "replanned"):
            k = min(range(len(t)), key=lambda i: abs(t[i] - num(e["t"])))
            ax.plot(num(tr[k]["x"]), num(tr[k]["y"]), "rx" if e["kind"] == "band_separated"
                    else "g^", ms=8)
    ax.set_title("Fig. 12: path of the mobile manipulator (x: band cut, ^: return, replan)")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    save(fig, os.path.join(run, "fig12_top_view.png"))
    plt.close(fig)

    # Fig. 13: platform position and orientation.
    fig, axs = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for a, k, lab in zip(axs, ("x", "y", "theta"), ("x [m]", "y [m]", "theta [rad]")):
        a.plot(t, col(tr, k))
        a.set_ylabel(lab)
        a.grid(alpha=0.3)
    axs[0].set_title("Fig. 13: platform position and orientation")
    axs[-1].set_xlabel("t [s]")
    fig.tight_layout()
    save(fig, os.path.join(run, "fig13_pose.png"))
    plt.close(fig)

    # Fig. 14: linear velocity.
    fig, ax = plt.subplots(figsize=(9, 4))
    shade_doorway(ax, checks)
    ax.plot(t, col(tr, "v"), label="v (plant)")
    ax.plot(t, col(tr, "v_d"), "--", lw=0.8, label="v_d (reference)")
    for e in events:
        if e["kind"] == "band_separated":
            ax.axvline(num(e["t"]), color="r", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("v [m/s]")
    ax.set_title("Fig. 14: platform linear velocity (red: band cut)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, os.path.join(run, "fig14_velocity.png"))
    plt.close(fig)

    # Fig. 15: arm joint angles.
    joints = [k for k in ARM_KEYS if k in tr[0]] if tr else []
    fig, ax = plt.subplots(figsize=(9, 4))
    shade_doorway(ax, checks)
    for j in joints:
        ax.plot(t, col(tr, j), label=j)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("joint angle [rad]")
    ax.set_title("Fig. 15: arm joint angles")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=3)
    fig.tight_layout()
    save(fig, os.path.join(run, "fig15_arm_joints.png"))
    plt.close(fig)

    # Stability margin.
    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.plot(t, col(tr, "zmp_margin"))
    ax.axhline(0.0, color="r", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("ZMP margin [m]")
    ax.set_title("tip-over stability margin (plant ZMP to support polygon edge)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, os.path.join(run, "stability_margin.png"))
    plt.close(fig)

    # Currents and voltages.
    motors = [k[2:] for k in (tr[0].keys() if tr else []) if k.startswith("i_")]
    fig, axs = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for m in motors:
        axs[0].plot(t, col(tr, "i_" + m), lw=0.8, label=m)
        axs[1].plot(t, col(tr, "u_" + m), lw=0.8, label=m)
    axs[0].set_ylabel("armature current [A]")
    axs[1].set_ylabel("voltage [V]")
    axs[1].set_xlabel("t [s]")
    axs[0].set_title("motor currents and applied voltages")
    axs[0].legend(fontsize=7, ncol=4)
    for a in axs:
        a.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, os.path.join(run, "currents_voltages.png"))
    plt.close(fig)

    # Tracking errors.
    fig, axs = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    axs[0].plot(t, col(tr, "track_v"), label="v_d - v [m/s]")
    axs[0].plot(t, col(tr, "track_omega"), label="omega_d - omega [rad/s]")
    for j in joints:
        axs[1].plot(t, col(tr, "track_" + j), lw=0.8, label=j)
    axs[0].set_ylabel("platform")
    axs[1].set_ylabel("arm q_d - q [rad]")
    axs[1].set_xlabel("t [s]")
    axs[0].set_title("tracking errors")
    for a in axs:
        a.grid(alpha=0.3)
        a.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    save(fig, os.path.join(run, "tracking_errors.png"))
    plt.close(fig)

    # MENN weight norms.
    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.plot(t, col(tr, "weight_norm_arm"), label="arm MENN ||Z||_F")
    ax.plot(t, col(tr, "weight_norm_platform"), label="platform MENN ||Z||_F")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("weight norm")
    ax.set_title("MENN weight norms")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, os.path.join(run, "weight_norms.png"))
    plt.close(fig)

    animate(run, scene, tr, fp)
    figures_3d(run, scene, tr, events)


def figures_3d(run, scene, tr, events):
    """Figs. 16-19: the robot in 3-D at the start, in the doorway, when the
    moving obstacle cuts the band, and the arm's manoeuvre at the goal; and
    arm_platform.gif, the robot in 3-D following it through the run."""
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3-D projection)
    from matplotlib.animation import FuncAnimation, PillowWriter

    import robot3d

    if not tr:
        return
    with open(os.path.join(run, "config.json")) as f:
        config = json.load(f)
    robot = robot3d.Robot(config["robot"])
    arm = [k for k in ARM_KEYS if k in tr[0]]

    def state(k):
        r = tr[k]
        return (num(r["x"]), num(r["y"]), num(r["theta"])), {j: num(r[j]) for j in arm}

    def index_at(t):
        return min(range(len(tr)), key=lambda k: abs(num(tr[k]["t"]) - t))

    def event_time(kind):
        for e in events:
            if e["kind"] == kind:
                return num(e["t"])
        return None

    door = next((k for k, r in enumerate(tr) if num(r["x"]) >= 6.0), None)
    shots = [("fig16_start.png", "Fig. 16: the robot at the start", [0]),
             ("fig17_doorway.png", "Fig. 17: the robot in the doorway",
              [door] if door is not None else [])]
    cut = event_time("band_separated")
    shots.append(("fig18_moving_obstacle.png",
                  "Fig. 18: the moving obstacle cuts the band (t = %s s)" %
                  ("%.1f" % cut if cut is not None else "-"),
                  [index_at(cut)] if cut is not None else []))
    t0, t1 = event_time("task_started"), event_time("task_done")
    if t0 is not None:
        t1 = t1 if t1 is not None else num(tr[-1]["t"])
        ks = sorted({index_at(t0 + (t1 - t0) * i / 4.0) for i in range(5)})
        shots.append(("fig19_goal_task.png",
                      "Fig. 19: the arm's manoeuvre at the goal (t = %.1f-%.1f s)" % (t0, t1), ks))
    else:
        shots.append(("fig19_goal_task.png", "Fig. 19: the robot at the goal (no task pose)",
                      [len(tr) - 1]))
    for name, title, ks in shots:
        if not ks:
            continue
        fig = plt.figure(figsize=(7, 6))
        ax = fig.add_subplot(projection="3d")
        t = num(tr[ks[-1]]["t"])
        robot3d.draw_world_3d(ax, scene, t, moving_pose, robot3d.view_of(state(ks[-1])[0]))
        for i, k in enumerate(ks):
            pose, q = state(k)
            robot3d.draw_robot(ax, robot, pose, q, arm, alpha=0.35 + 0.65 * (i + 1) / len(ks))
        pose, _ = state(ks[-1])
        robot3d.frame_axes(ax, pose)
        ax.view_init(elev=22, azim=-60 + math.degrees(pose[2]))
        ax.set_title("%s\nt = %.1f s" % (title, t), fontsize=9)
        fig.tight_layout()
        save(fig, os.path.join(run, name))
        plt.close(fig)

    # The animation: one frame every 4 s of the run, the camera following.
    t_end = num(tr[-1]["t"])
    frames = [index_at(4.0 * i) for i in range(int(t_end / 4.0) + 1)]
    fig = plt.figure(figsize=(5, 4.5))
    ax = fig.add_subplot(projection="3d")

    def update(i):
        ax.cla()
        k = frames[i]
        pose, q = state(k)
        robot3d.draw_world_3d(ax, scene, num(tr[k]["t"]), moving_pose,
                              robot3d.view_of(pose, 1.5))
        robot3d.draw_robot(ax, robot, pose, q, arm)
        robot3d.frame_axes(ax, pose, half=1.5)
        ax.view_init(elev=25, azim=-60 + math.degrees(pose[2]))
        ax.set_title("t = %.0f s" % num(tr[k]["t"]), fontsize=9)

    anim = FuncAnimation(fig, update, frames=len(frames), blit=False)
    out = os.path.join(run, "arm_platform.gif")
    write_via_private_dir(out, lambda name: anim.save(name, writer=PillowWriter(fps=5), dpi=60))
    plt.close(fig)


def animate(run, scene, tr, fp):
    """Top view, one frame per second of the run, 10 frames per second.
    The world and the axes are drawn once; each frame redraws only the
    path, the robots and the title over that background (blitting), and
    Pillow writes the frames: the same frames as matplotlib's PillowWriter
    at a fifth of its time."""
    from PIL import Image

    if not tr:
        return
    t_end = num(tr[-1]["t"])
    step = max(1, int(round(1.0 / max(num(tr[1]["t"]) - num(tr[0]["t"]), 1e-9))))
    frames = tr[::step]
    fig, ax = plt.subplots(figsize=(8, 4), dpi=70)
    draw_world(ax, scene)
    path, = ax.plot([], [], "b-", lw=1, animated=True)
    robot = Polygon([[0, 0]], color="tab:blue", alpha=0.7, animated=True)
    ax.add_patch(robot)
    movers = []
    for m in scene["moving"]:
        p = Polygon([[0, 0]], color="tab:red", alpha=0.6, animated=True)
        ax.add_patch(p)
        movers.append((m, p))
    title = ax.set_title("")
    title.set_animated(True)
    xs, ys = [], []
    fig.canvas.draw()
    background = fig.canvas.copy_from_bbox(fig.bbox)
    images = []
    for r in frames:
        x, y, th, tt = num(r["x"]), num(r["y"]), num(r["theta"]), num(r["t"])
        xs.append(x)
        ys.append(y)
        path.set_data(xs, ys)
        robot.set_xy(transform(fp, x, y, th))
        for m, p in movers:
            pose = moving_pose(m, tt)
            if m["footprint"]:
                p.set_xy(transform(m["footprint"], pose[1], pose[2], pose[3]))
            else:
                p.set_xy(transform([[m["radius"] * math.cos(a / 8 * math.pi),
                                     m["radius"] * math.sin(a / 8 * math.pi)]
                                    for a in range(16)], pose[1], pose[2], 0.0))
        title.set_text("t = %.0f s of %.0f s" % (tt, t_end))
        fig.canvas.restore_region(background)
        for artist in [path, robot] + [p for _, p in movers] + [title]:
            ax.draw_artist(artist)
        images.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba()).copy()))
    out = os.path.join(run, "top_view.gif")
    write_file(out, lambda f: images[0].save(f, format="GIF", save_all=True,
                                             append_images=images[1:], duration=100, loop=0))
    plt.close(fig)


if __name__ == "__main__":
    main()
