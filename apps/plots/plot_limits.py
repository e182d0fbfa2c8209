"""The figure of `ommpc compare --time-scale`: each controller's position error against the time
scale, one panel per trajectory.

usage: python3 plot_limits.py REPORT_DIR/limits.csv
writes limits.png beside it: the mean (top row) and maximum (bottom row) position error against
the time scale, log scale, each controller in its colour of every figure, one legend beside the
panels; a failed run (diverged, or the controller reported it cannot control) is a cross.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_common import controller_style, log_axis, save  # noqa: E402  (inlined by apps/embed_scripts.cmake)
from matplotlib.lines import Line2D  # noqa: E402

METRICS = (("pos_err_mean_m", "mean position error [m]"),
           ("pos_err_max_m", "max position error [m]"))


def series(rows, traj, ctrl, key):
    """(scales, values of `key`, failed flags) of one controller on one trajectory, by scale."""
    rs = sorted((r for r in rows if r["trajectory"] == traj and r["controller"] == ctrl),
                key=lambda r: float(r["scale"]))
    return (np.array([float(r["scale"]) for r in rs]), np.array([float(r[key]) for r in rs]),
            np.array([r["failed"] == "1" for r in rs], dtype=bool))


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    path = sys.argv[1]
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    trajs = list(dict.fromkeys(r["trajectory"] for r in rows))
    ctrls = list(dict.fromkeys(r["controller"] for r in rows))
    fig, axes = plt.subplots(2, len(trajs), figsize=(4.6 * len(trajs) + 1.5, 7.5), squeeze=False,
                             sharex=True, sharey="row")
    for row, (key, label) in zip(axes, METRICS):
        for ax, traj in zip(row, trajs):
            for c in ctrls:
                s, v, failed = series(rows, traj, c, key)
                if len(s):
                    ax.plot(s, v, marker="o", ms=4, **controller_style(c, ctrls))
                    ax.plot(s[failed], v[failed], "x", color="k", ms=10, mew=2)
        row[0].set_ylabel(label)
    for ax, traj in zip(axes[0], trajs):
        ax.set_title(traj)
    for ax in axes[1]:
        ax.set_xlabel("time scale s")
    for ax in axes[:, 0]:
        log_axis(ax)
    handles = [Line2D([], [], marker="o", ms=4, label=c, **controller_style(c, ctrls))
               for c in ctrls]
    handles.append(Line2D([], [], marker="x", color="k", ms=10, mew=2, ls="", label="failed"))
    fig.legend(handles=handles, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    fig.suptitle("position error against the time scale (log scale); × a failed run")
    fig.tight_layout()
    save(fig, os.path.join(os.path.dirname(os.path.abspath(path)), "limits.png"))


if __name__ == "__main__":
    main()
