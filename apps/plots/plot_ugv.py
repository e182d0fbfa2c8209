"""Figures of an `ommpc sim ugv` log, in the manner of the paper's Fig. 10.

usage: python3 plot_ugv.py LOG.csv   (LOG_surface.csv beside it holds the surface samples,
config.yaml the input bounds)
writes LOG_tracking.png: the 3-D path over the shaded surface; the speed (plant, command,
reference) and the yaw-rate command against the MPC's bounds; the position and orientation
errors.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_common import REF_STYLE, config_bounds, draw_bounds, legend_right, load, plot_tracked, save  # noqa: E402  (inlined by apps/embed_scripts.cmake)
from matplotlib import cm  # noqa: E402
from matplotlib.colors import LightSource  # noqa: E402


def surface_panel(ax, d, stem):
    spath = stem + "_surface.csv"
    if os.path.exists(spath):
        s = load(spath)
        xs, ys = np.unique(s["x"]), np.unique(s["y"])
        if len(s["x"]) > 3 and len(xs) * len(ys) == len(s["x"]):
            Z = s["z"].reshape(len(ys), len(xs))
            X, Y = np.meshgrid(xs, ys)
            rgb = LightSource(azdeg=315, altdeg=45).shade(Z, cmap=cm.terrain, vert_exag=1.0,
                                                          blend_mode="soft")
            ax.plot_surface(X, Y, Z, facecolors=rgb, rstride=1, cstride=1, linewidth=0,
                            antialiased=False, alpha=0.5, shade=False, zorder=1)
    ax.plot(d["p_ref.x"], d["p_ref.y"], d["p_ref.z"] + 0.05, color="tab:red", label="reference",
            zorder=3, **REF_STYLE)
    ax.plot(d["p.x"], d["p.y"], d["p.z"] + 0.05, color="tab:blue", lw=1.2, label="driven", zorder=4)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, 1.0))
    ax.set_title("path on the surface")


def input_panels(axs, d, path):
    t = d["t"]
    plot_tracked(axs[0], t, d["speed"], d["u.v_x"], "tab:blue", label="plant")
    axs[0].plot([], [], color="tab:blue", label="command", **REF_STYLE)
    axs[0].plot(t, d["u_ref.v_x"], color="k", ls=":", lw=1.2, label="reference")
    draw_bounds(axs[0], config_bounds(path, "mpc.speed_min", "mpc.speed_max"),
                np.concatenate([d["speed"], d["u_ref.v_x"]]))
    axs[0].set_ylabel("speed $v_x$ [m/s]")
    axs[0].set_title(f"speed (mean error {np.mean(d['speed_err']):.3f} m/s)")
    legend_right(axs[0])
    plot_tracked(axs[1], t, d["u.w_z"], d["u_ref.w_z"], "tab:green", label="command")
    axs[1].plot([], [], color="tab:green", label="reference", **REF_STYLE)
    draw_bounds(axs[1], config_bounds(path, "mpc.yaw_rate_max", symmetric=True),
                np.concatenate([d["u.w_z"], d["u_ref.w_z"]]))
    axs[1].set_ylabel(r"yaw rate $\omega_z$ [rad/s]")
    axs[1].set_title("yaw-rate command")
    legend_right(axs[1])


def main():
    path = sys.argv[1]
    stem = os.path.splitext(path)[0]
    d = load(path)
    t = d["t"]
    fig = plt.figure(figsize=(15, 8.5))
    gs = fig.add_gridspec(4, 2, width_ratios=[1.0, 0.95], hspace=0.55, wspace=0.3)
    fig.suptitle(os.path.basename(stem).replace("_on_", " on ") + ": on-manifold MPC on S × SO(2)")
    surface_panel(fig.add_subplot(gs[:, 0], projection="3d", computed_zorder=False), d, stem)
    axs = [fig.add_subplot(gs[0, 1])]
    axs += [fig.add_subplot(gs[k, 1], sharex=axs[0]) for k in (1, 2, 3)]
    input_panels(axs[:2], d, path)
    axs[2].plot(t, d["pos_err"], "k-")
    axs[2].set_ylabel("position\nerror [m]")
    axs[2].set_title(f"position error (mean {np.mean(d['pos_err']):.3f} m)")
    axs[3].plot(t, d["yaw_err_deg"], "k-")
    axs[3].set_ylabel("orientation\nerror [deg]")
    axs[3].set_xlabel("t [s]")
    axs[3].set_title(f"orientation error (mean {np.mean(d['yaw_err_deg']):.2f}°)")
    save(fig, stem + "_tracking.png")
    plt.close(fig)


if __name__ == "__main__":
    main()
