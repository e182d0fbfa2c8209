"""Figures of an `ommpc sim quadrotor` log (CSV), in the manner of the paper's Figs. 7 and 8.

usage: python3 plot_quadrotor.py LOG.csv   (config.yaml beside it gives the input bounds)
writes beside the log
LOG_tracking.png: the 3-D path, the position (x, y, z) and speed against the reference, the
position error, the geodesic attitude error |Log(R_ref^T R)|, and the thrust and each body rate,
plant and command, against the MPC's bounds (and the motors' total thrust on the realistic
plant);
LOG_timing.png: the position error with the speed (the paper's Fig. 8a), and the computation
time per control cycle over time and as a distribution.
"""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_common import XYZ_COLOURS, config_bounds, config_entry, config_value, draw_bounds, equal_box, legend_right, load, log_axis, plot_tracked, save, style_legend  # noqa: E402  (inlined by apps/embed_scripts.cmake)

G = 9.81


def norm3(d, prefix):
    return np.sqrt(d[prefix + "x"] ** 2 + d[prefix + "y"] ** 2 + d[prefix + "z"] ** 2)


def input_bounds(path):
    """The MPC's thrust bound from config.yaml and the most the realistic plant's four motors
    give (m/s^2), each None when not in the file."""
    motors = None
    if config_entry(path, "sim.plant") == "realistic":
        per_motor = config_value(path, "plant.motor.thrust_max")
        mass = config_value(path, "plant.mass")
        if per_motor is not None and mass:
            motors = 4.0 * per_motor / mass
    return config_value(path, "mpc.thrust_max"), motors


def path_panel(ax, d):
    ax.plot(d["p_ref.x"], d["p_ref.y"], d["p_ref.z"], color="tab:red", lw=4.0, alpha=0.25,
            label="reference")
    ax.plot(d["p.x"], d["p.y"], d["p.z"], color="tab:blue", lw=1.0, label="flown")
    equal_box(ax, np.vstack([np.concatenate([d["p." + c], d["p_ref." + c]]) for c in "xyz"]))
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, 1.0))
    ax.set_title("3-D path")


def error_panels(ax_pos, ax_att, d):
    t = d["t"]
    for c, col in zip("xyz", XYZ_COLOURS):
        ax_pos.plot(t, d["p." + c] - d["p_ref." + c], color=col, lw=1.0, label=c)
    ax_pos.plot(t, d["pos_err"], color="k", lw=1.4, label="|e|")
    ax_pos.set_ylabel("position error [m]")
    ax_pos.set_title(f"position error (mean {np.mean(d['pos_err']):.3f} m)")
    att = d["att_err_deg"]
    ax_att.plot(t, att, color="k", lw=1.2)
    if len(att) and np.max(att) > 30.0 * max(float(np.median(att)), 1e-9):
        log_axis(ax_att, floor=1e-3)  # a few large errors (a step, a flip lost) beside small ones
    ax_att.set_ylabel(r"angle of $R_{ref}^T R$ [deg]")
    ax_att.set_xlabel("t [s]")
    ax_att.set_title(f"geodesic attitude error (mean {np.mean(att):.2f}°, "
                     f"max {np.max(att):.2f}°)")


def position_panels(axs, d):
    t = d["t"]
    for ax, c, col in zip(axs, "xyz", XYZ_COLOURS):
        plot_tracked(ax, t, d["p." + c], d["p_ref." + c], col)
        ax.set_ylabel(f"{c} [m]")
    axs[0].set_title("position and speed")
    plot_tracked(axs[3], t, norm3(d, "v."), norm3(d, "v_ref."), "tab:gray")
    axs[3].set_ylabel("speed [m/s]")
    axs[3].set_xlabel("t [s]")


def input_panels(axs, d, path):
    t = d["t"]
    tmax, motors = input_bounds(path)
    plot_tracked(axs[0], t, d["thrust_actual"], d["u.a_T"], "tab:brown")
    draw_bounds(axs[0], config_bounds(path, "mpc.thrust_min", "mpc.thrust_max"))
    if motors is not None:
        axs[0].axhline(motors, color="tab:red", ls=":", lw=1.2)
        axs[0].annotate(f"motors' max {motors:.1f}", xy=(0.0, motors),
                        xycoords=("axes fraction", "data"), xytext=(3, 2),
                        textcoords="offset points", fontsize=9, color="tab:red")
    top = max(tmax or 0.0, motors or 0.0, float(np.max(d["thrust_actual"], initial=0.0)))
    axs[0].set_ylim(0.0, 1.12 * top if top > 0 else None)
    axs[0].set_ylabel(r"thrust $a_T$ [m/s$^2$]")
    axs[0].secondary_yaxis("right", functions=(lambda a: a / G, lambda a: a * G)).set_ylabel("[g]")
    axs[0].set_title("thrust and body rates")
    for ax, c, col in zip(axs[1:], "xyz", XYZ_COLOURS):
        plot_tracked(ax, t, d["omega." + c], d["u.w" + c], col)
        draw_bounds(ax, config_bounds(path, "mpc.rate_max", symmetric=True))
        ax.set_ylabel(rf"$\omega_{c}$ [rad/s]")
    axs[-1].set_xlabel("t [s]")


def tracking_figure(path, d, stem):
    fig = plt.figure(figsize=(14, 11))
    gs = fig.add_gridspec(4, 3, width_ratios=[1.15, 1.0, 1.0], hspace=0.45, wspace=0.42)
    path_panel(fig.add_subplot(gs[0:2, 0], projection="3d"), d)
    left = fig.add_subplot(gs[2, 0])
    error_panels(left, fig.add_subplot(gs[3, 0], sharex=left), d)
    mid = [fig.add_subplot(gs[0, 1])]
    mid += [fig.add_subplot(gs[i, 1], sharex=mid[0]) for i in (1, 2, 3)]
    position_panels(mid, d)
    right = [fig.add_subplot(gs[i, 2], sharex=mid[0]) for i in range(4)]
    input_panels(right, d, path)
    keys = [("x", XYZ_COLOURS[0]), ("y", XYZ_COLOURS[1]), ("z", XYZ_COLOURS[2]), ("|e|", "k")]
    fig.legend(handles=style_legend(colours=keys), loc="lower center", ncol=7,
               bbox_to_anchor=(0.5, 0.0), frameon=False)
    fig.suptitle(f"{os.path.basename(stem)}: on-manifold MPC", y=0.93)
    fig.subplots_adjust(bottom=0.07)
    save(fig, stem + "_tracking.png")
    plt.close(fig)


def timing_figure(d, stem):
    t, us = d["t"], d["solve_us"]
    fig, axs = plt.subplots(1, 3, figsize=(14, 4.6), gridspec_kw={"width_ratios": [1.3, 1.3, 0.8]})
    ax = axs[0]
    sc = ax.scatter(norm3(d, "v."), d["pos_err"], c=t, s=4, cmap="viridis")
    fig.colorbar(sc, ax=ax, pad=0.02).set_label("t [s]")
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("position error [m]")
    ax.set_title("position error against speed")
    med, p99 = (np.median(us), np.percentile(us, 99)) if len(us) else (math.nan, math.nan)
    ax = axs[1]
    ax.plot(t, us, color="k", lw=0.5)
    ax.axhline(med, color="tab:blue", ls="--", label=f"median {med:.1f} µs")
    ax.axhline(p99, color="tab:red", ls="--", label=f"p99 {p99:.1f} µs")
    log_axis(ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("time per control cycle [µs]")
    ax.set_title("computation time per control cycle")
    ax = axs[2]
    if len(us):
        ax.hist(us, bins=np.geomspace(max(np.min(us), 1e-3), max(np.max(us), 2e-3), 40),
                orientation="horizontal", color="0.4")
    log_axis(ax)
    ax.set_ylim(axs[1].get_ylim())
    ax.set_xlabel("control cycles")
    ax.set_title("distribution")
    legend_right(ax, handles=axs[1].get_legend_handles_labels()[0])
    fig.suptitle(f"{os.path.basename(stem)}: error against speed, computation per control cycle")
    fig.tight_layout()
    save(fig, stem + "_timing.png")
    plt.close(fig)


def main():
    path = sys.argv[1]
    d = load(path)
    stem = os.path.splitext(path)[0]
    tracking_figure(path, d, stem)
    timing_figure(d, stem)
    if not math.isfinite(float(np.sum(d["pos_err"]))):
        sys.exit("non-finite values in " + path)


if __name__ == "__main__":
    main()
