"""The figure of `ommpc sim quadrotor --scenario recovery`: one trial (--figure-trial, by
default trial 0, an exactly inverted start) flown by each controller.

usage: python3 plot_recovery.py trialN-CONTROLLER.csv [...]
writes recovery_trialN.png beside the first log: left, the 3-D paths from the start (dot) to the
target (star) above the floor z = 0, with the body z axis (the thrust direction) drawn every
50 ms over the first second for the first ommpc controller; right, the position error, the
height and the tilt (angle of the body z axis from up) against time; one legend below, each
controller in its colour of every figure (plot_common).
"""
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_common import controller_style, load, log_axis, save  # noqa: E402  (inlined by apps/embed_scripts.cmake)


def split_name(path):
    """(trial tag, controller) of a log named trialN-CONTROLLER.csv."""
    stem = os.path.splitext(os.path.basename(path))[0]
    m = re.match(r"^(trial[0-9]+)-(.+)$", stem)
    return (m.group(1), m.group(2)) if m else ("trial", stem)


def body_z(d):
    """The body z axis in the world, R e_3, from the logged quaternion."""
    w, x, y, z = d["R.qw"], d["R.qx"], d["R.qy"], d["R.qz"]
    return np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=1)


def main():
    paths = sys.argv[1:]
    if not paths:
        sys.exit(__doc__)
    tag = split_name(paths[0])[0]
    logs = [(split_name(p)[1], load(p)) for p in paths]
    fig = plt.figure(figsize=(16, 7.5))
    grid = fig.add_gridspec(3, 2, width_ratios=[1.15, 1.0], left=0.02, right=0.98, wspace=0.12,
                            hspace=0.3, top=0.92, bottom=0.08)
    ax = fig.add_subplot(grid[:, 0], projection="3d")
    right = [fig.add_subplot(grid[i, 1]) for i in range(3)]
    target = None
    arrows = next((n for n, _ in logs if n.startswith("ommpc")), None)
    names = [n for n, _ in logs]
    for name, d in logs:
        if len(d["t"]) == 0:
            continue
        st = controller_style(name, names)
        c = st["color"]
        p = np.stack([d["p.x"], d["p.y"], d["p.z"]], axis=1)
        target = np.array([d["p_ref.x"][0], d["p_ref.y"][0], d["p_ref.z"][0]])
        ax.plot(p[:, 0], p[:, 1], p[:, 2], label=name, **st)
        if name == arrows:
            b = body_z(d)
            idx = np.arange(0, min(len(d["t"]), 101), 5)
            ax.quiver(p[idx, 0], p[idx, 1], p[idx, 2], b[idx, 0], b[idx, 1], b[idx, 2],
                      length=0.35, color=c, alpha=0.6, linewidth=1)
        tilt = np.degrees(np.arccos(np.clip(body_z(d)[:, 2], -1.0, 1.0)))
        right[0].plot(d["t"], d["pos_err"], **st)
        right[1].plot(d["t"], d["p.z"], **st)
        right[2].plot(d["t"], tilt, **st)
    d0 = logs[0][1]
    start = np.array([d0["p.x"][0], d0["p.y"][0], d0["p.z"][0]])
    v0 = np.array([d0["v.x"][0], d0["v.y"][0], d0["v.z"][0]])
    tilt0 = np.degrees(np.arccos(np.clip(body_z(d0)[0, 2], -1.0, 1.0)))
    ax.scatter(*start, color="k", s=40, label="start")
    if target is not None:
        ax.scatter(*target, color="k", marker="*", s=160, label="target")
    lim = ax.get_xlim(), ax.get_ylim()
    xx, yy = np.meshgrid(np.linspace(*lim[0], 2), np.linspace(*lim[1], 2))
    ax.plot_surface(xx, yy, 0 * xx, color="tab:red", alpha=0.12)
    ax.set_zlim(bottom=min(0.0, ax.get_zlim()[0]))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    fig.suptitle(f"Recovery {tag}: start tilted {tilt0:.0f}°, |v| = {np.linalg.norm(v0):.1f} m/s "
                 f"(v_z = {v0[2]:.1f}), floor z = 0 shaded; body z axis every 50 ms for {arrows}")
    fig.legend(*ax.get_legend_handles_labels(), loc="upper center", ncol=8,
               bbox_to_anchor=(0.5, 0.0), frameon=False)
    right[0].set_ylabel("position error (m)")
    log_axis(right[0])
    right[0].axhline(0.1, color="k", ls=":", lw=1)
    right[0].annotate("success: 0.1 m", xy=(1.0, 0.1), xycoords=("axes fraction", "data"),
                      xytext=(-3, 2), textcoords="offset points", ha="right", fontsize=9)
    right[1].set_ylabel("height z (m)")
    right[1].axhline(0.0, color="tab:red", lw=1)
    right[1].annotate("floor", xy=(1.0, 0.0), xycoords=("axes fraction", "data"), xytext=(-3, 2),
                      textcoords="offset points", ha="right", fontsize=9, color="tab:red")
    right[2].set_ylabel("tilt (deg)")
    right[2].set_xlabel("t (s)")
    save(fig, os.path.join(os.path.dirname(os.path.abspath(paths[0])), f"recovery_{tag}.png"))


if __name__ == "__main__":
    main()
