"""Figures of `ommpc sim slung-load` logs (one CSV per controller, same trajectory and plant).

usage: python3 plot_slung_load.py LOG.csv [LOG.csv ...]
writes slung-load_tracking.png beside the first log: the load's path seen from above (reference,
each controller's load, the load-aware quadrotor), the load position error, the swing angle of
the cable from the vertical (each controller and the reference's), and the cable tension; one
legend below the panels, the reference a wide grey band under the flown lines.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_common import REF_STYLE, config_value, controller_colour, load, save  # noqa: E402  (inlined by apps/embed_scripts.cmake)

LABELS = {"ommpc": "ommpc (load-aware)", "ommpc-unaware": "ommpc-unaware (quadrotor only)"}


def controller_of(path):
    stem = os.path.splitext(os.path.basename(path))[0]
    return stem[len("slung-load-"):] if stem.startswith("slung-load-") else stem


def main():
    paths = sys.argv[1:]
    runs = [(controller_of(p), load(p)) for p in paths]
    fig = plt.figure(figsize=(16, 9), constrained_layout=True)
    gs = fig.add_gridspec(3, 2, width_ratios=[1.0, 1.1])

    ax = fig.add_subplot(gs[:, 0])
    d0 = runs[0][1]
    names = [n for n, _ in runs]
    ax.plot(d0["ref_p0"], d0["ref_p1"], color="k", label="reference",
            **REF_STYLE)
    for name, d in runs:
        ax.plot(d["p0"], d["p1"], color=controller_colour(name, names), linewidth=1.4,
                label=LABELS.get(name, name))
    L = config_value(paths[0], "cable_length")
    for name, d in runs:
        if name == "ommpc" and L is not None:  # the quadrotor at p - L q
            ax.plot(d["p0"] - L * d["q0"], d["p1"] - L * d["q1"], color="tab:blue", alpha=0.35,
                    linewidth=1.0, label="the load-aware one's quadrotor")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("load path, seen from above")
    fig.legend(*ax.get_legend_handles_labels(), loc="upper center", ncol=4,
               bbox_to_anchor=(0.5, 0.0), frameon=False)

    ax = fig.add_subplot(gs[0, 1])
    for name, d in runs:
        ax.plot(d["t"], d["load_err"] * 100.0, color=controller_colour(name, names))
    ax.set_ylabel("load position error (cm)")
    ax.set_title("tracking of the load")

    ax = fig.add_subplot(gs[1, 1], sharex=ax)
    qz = np.clip(-d0["ref_q2"], -1.0, 1.0)
    ax.plot(d0["t"], np.degrees(np.arccos(qz)), color="k", **REF_STYLE)
    for name, d in runs:
        ax.plot(d["t"], d["swing_deg"], color=controller_colour(name, names))
    ax.set_ylabel("swing from vertical (deg)")
    ax.set_title("cable swing")

    ax = fig.add_subplot(gs[2, 1], sharex=ax)
    for name, d in runs:
        ax.plot(d["t"], d["tension"], color=controller_colour(name, names))
    ax.axhline(0.0, color="0.3", linestyle=":", linewidth=1)
    ax.annotate("slack below", xy=(1.0, 0.0), xycoords=("axes fraction", "data"), xytext=(-3, 2),
                textcoords="offset points", ha="right", fontsize=9, color="0.25")
    ax.set_ylabel("cable tension (N)")
    ax.set_title("cable tension")
    ax.set_xlabel("t (s)")
    save(fig, os.path.join(os.path.dirname(os.path.abspath(paths[0])), "slung-load_tracking.png"))


if __name__ == "__main__":
    main()
