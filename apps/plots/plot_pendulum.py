"""Figures of an `ommpc sim pendulum` log.

usage: python3 plot_pendulum.py LOG.csv   (config.yaml beside it gives the input bound)
writes LOG_tracking.png: the direction q on the sphere with the reference (both poles marked),
the geodesic direction error on a log scale, the rate error, and the inputs (MPC thin, reference
wide) against their bound.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_common import config_bounds, draw_bounds, legend_right, load, log_axis, plot_tracked, save, style_legend  # noqa: E402  (inlined by apps/embed_scripts.cmake)


def main():
    path = sys.argv[1]
    stem = os.path.splitext(path)[0]
    d = load(path)
    t = d["t"]
    fig = plt.figure(figsize=(16, 9), constrained_layout=True)
    gs = fig.add_gridspec(3, 2, width_ratios=[1.05, 1.0])

    ax = fig.add_subplot(gs[:, 0], projection="3d")
    u, v = np.mgrid[0:2 * np.pi:40j, 0:np.pi:20j]
    ax.plot_wireframe(np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v), color="0.85",
                      linewidth=0.5)
    ax.plot(d["ref_q0"], d["ref_q1"], d["ref_q2"], color="tab:orange", linewidth=3.0,
            alpha=0.6, label="reference $q^d$")
    ax.plot(d["q0"], d["q1"], d["q2"], color="tab:blue", linewidth=1.4, label="pendulum $q$")
    ax.scatter([0, 0], [0, 0], [1, -1], color="k", s=30)
    ax.text(0, 0, 1.12, "north pole", ha="center")
    ax.text(0, 0, -1.32, "south pole", ha="center")
    if len(t):
        ax.scatter([d["q0"][0]], [d["q1"][0]], [d["q2"][0]], color="tab:blue", s=40)
        ax.text(d["q0"][0], d["q1"][0], d["q2"][0] + 0.1, "start", color="tab:blue")
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.set_zlim(-1, 1)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.set_title("direction on $S^2$")
    ax.legend(loc="upper left")

    ax = fig.add_subplot(gs[0, 1])
    ax.semilogy(t, np.maximum(d["angle_err_deg"], 1e-9), color="tab:blue")
    log_axis(ax)
    draw_bounds(ax, [(1.0, "1°")])
    ax.set_ylabel("direction error (deg)")
    ax.set_title("geodesic error of $q$")

    ax = fig.add_subplot(gs[1, 1], sharex=ax)
    ax.semilogy(t, np.maximum(d["rate_err"], 1e-12), color="tab:green")
    log_axis(ax)
    ax.set_ylabel(r"$|\omega - \omega^d|$ (rad/s)")
    ax.set_title("rate error")

    ax = fig.add_subplot(gs[2, 1], sharex=ax)
    for j, c in enumerate(["tab:red", "tab:green", "tab:blue"]):
        plot_tracked(ax, t, d["u%d" % j], d["ref_u%d" % j], c, label="$u_%d$" % j)
    draw_bounds(ax, config_bounds(path, "mpc.accel_max", symmetric=True))
    ax.set_ylabel(r"input $\dot\omega$ (rad/s$^2$)")
    ax.set_xlabel("t (s)")
    ax.set_title("inputs against the bound")
    handles = ax.get_legend_handles_labels()[0] + style_legend(state="MPC", ref="reference")
    legend_right(ax, handles=handles)
    save(fig, stem + "_tracking.png")


if __name__ == "__main__":
    main()
