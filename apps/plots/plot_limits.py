"""The figure of `ommpc compare --time-scale`: each controller's position error against the time
scale, one panel per trajectory.

usage: python3 plot_limits.py REPORT_DIR/limits.csv
writes limits.png beside it: mean position error (solid) and maximum (dotted) against the time
scale, log scale; a failed run (diverged, or the controller reported it cannot control) is a
cross.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_common import save  # noqa: E402  (inlined by apps/embed_scripts.cmake)

plt.rcParams.update({"font.size": 12, "axes.titlesize": 13, "legend.fontsize": 10})
COLORS = {"ommpc": "tab:blue", "ommpc-sqp": "tab:cyan", "euler-mpc": "tab:red",
          "attitude-mpc": "tab:green", "geometric": "tab:purple"}


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    path = sys.argv[1]
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    trajs = list(dict.fromkeys(r["trajectory"] for r in rows))
    ctrls = list(dict.fromkeys(r["controller"] for r in rows))
    fig, axes = plt.subplots(1, len(trajs), figsize=(5.2 * len(trajs), 4.6), squeeze=False)
    for ax, traj in zip(axes[0], trajs):
        for c in ctrls:
            rs = sorted((r for r in rows if r["trajectory"] == traj and r["controller"] == c),
                        key=lambda r: float(r["scale"]))
            if not rs:
                continue
            s = np.array([float(r["scale"]) for r in rs])
            mean = np.array([float(r["pos_err_mean_m"]) for r in rs])
            peak = np.array([float(r["pos_err_max_m"]) for r in rs])
            failed = np.array([r["failed"] == "1" for r in rs])
            col = COLORS.get(c, "tab:gray")
            ax.plot(s, mean, "-o", color=col, label=c)
            ax.plot(s, peak, ":", color=col)
            if failed.any():
                ax.plot(s[failed], mean[failed], "x", color="k", ms=11, mew=2)
        ax.set_yscale("log")
        ax.set_title(traj)
        ax.set_xlabel("time scale")
        ax.grid(alpha=0.3, which="both")
    axes[0][0].set_ylabel("position error (m): mean —, max ···; × failed")
    axes[0][0].legend(loc="upper left")
    fig.tight_layout()
    save(fig, os.path.join(os.path.dirname(os.path.abspath(path)), "limits.png"))


if __name__ == "__main__":
    main()
