"""The figure of `ommpc sim quadrotor --scenario recovery`: one exactly inverted start (trial 0)
flown by each controller.

usage: python3 plot_recovery.py inverted-CONTROLLER.csv [...]
writes recovery_inverted.png beside the first log: left, the 3-D paths from the start (dot) to
the target (star) above the floor z = 0, with the body z axis (the thrust direction) drawn every
50 ms over the first second for the controllers whose name starts with ommpc; right, the
position error, the height and the tilt (angle of the body z axis from up) against time.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_common import load, save  # noqa: E402  (inlined by apps/embed_scripts.cmake)

plt.rcParams.update({"font.size": 12, "axes.titlesize": 13, "legend.fontsize": 10})
COLOURS = ["tab:blue", "tab:green", "tab:orange", "tab:red", "tab:purple", "tab:brown",
           "tab:gray"]


def controller_of(path):
    stem = os.path.splitext(os.path.basename(path))[0]
    return stem[len("inverted-"):] if stem.startswith("inverted-") else stem


def body_z(d):
    """The body z axis in the world, R e_3, from the logged quaternion."""
    w, x, y, z = d["R.qw"], d["R.qx"], d["R.qy"], d["R.qz"]
    return np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=1)


def main():
    paths = sys.argv[1:]
    if not paths:
        sys.exit(__doc__)
    logs = [(controller_of(p), load(p)) for p in paths]
    fig = plt.figure(figsize=(15, 7.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    right = [fig.add_subplot(3, 2, 2 * i + 2) for i in range(3)]
    target = None
    for i, (name, d) in enumerate(logs):
        if len(d["t"]) == 0:
            continue
        c = COLOURS[i % len(COLOURS)]
        p = np.stack([d["p.x"], d["p.y"], d["p.z"]], axis=1)
        target = np.array([d["p_ref.x"][0], d["p_ref.y"][0], d["p_ref.z"][0]])
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color=c, lw=2, label=name)
        if name.startswith("ommpc"):
            b = body_z(d)
            idx = np.arange(0, min(len(d["t"]), 101), 5)
            ax.quiver(p[idx, 0], p[idx, 1], p[idx, 2], b[idx, 0], b[idx, 1], b[idx, 2],
                      length=0.35, color=c, alpha=0.6, linewidth=1)
        tilt = np.degrees(np.arccos(np.clip(body_z(d)[:, 2], -1.0, 1.0)))
        right[0].plot(d["t"], d["pos_err"], color=c, label=name)
        right[1].plot(d["t"], d["p.z"], color=c)
        right[2].plot(d["t"], tilt, color=c)
    start = np.array([logs[0][1]["p.x"][0], logs[0][1]["p.y"][0], logs[0][1]["p.z"][0]])
    ax.scatter(*start, color="k", s=40, label="start (inverted)")
    if target is not None:
        ax.scatter(*target, color="k", marker="*", s=160, label="target")
    lim = ax.get_xlim(), ax.get_ylim()
    xx, yy = np.meshgrid(np.linspace(*lim[0], 2), np.linspace(*lim[1], 2))
    ax.plot_surface(xx, yy, 0 * xx, color="tab:red", alpha=0.12)
    ax.set_zlim(bottom=min(0.0, ax.get_zlim()[0]))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title("An exactly inverted start (floor z = 0 shaded)")
    ax.legend(loc="upper left")
    right[0].set_ylabel("position error (m)")
    right[0].set_yscale("log")
    right[0].axhline(0.1, color="k", ls=":", lw=1)
    right[0].legend(loc="upper right")
    right[1].set_ylabel("height z (m)")
    right[1].axhline(0.0, color="tab:red", lw=1)
    right[2].set_ylabel("tilt (deg)")
    right[2].set_xlabel("t (s)")
    for a in right:
        a.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, os.path.join(os.path.dirname(os.path.abspath(paths[0])), "recovery_inverted.png"))


if __name__ == "__main__":
    main()
