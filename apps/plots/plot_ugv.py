"""Figures of an `ommpc sim ugv` log, in the manner of the paper's Fig. 10.

usage: python3 plot_ugv.py LOG.csv   (LOG_surface.csv beside it holds the surface samples)
writes LOG_tracking.png: 3-D path over the shaded surface, speed, position error, orientation
error.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_common import load, save  # noqa: E402  (inlined by apps/embed_scripts.cmake)
from matplotlib import cm  # noqa: E402
from matplotlib.colors import LightSource  # noqa: E402


def main():
    path = sys.argv[1]
    stem = os.path.splitext(path)[0]
    d = load(path)
    t = d["t"]
    fig = plt.figure(figsize=(16, 8))
    fig.suptitle(os.path.basename(stem).replace("_on_", " on ") + ": on-manifold MPC on S x SO(2)")
    ax = fig.add_subplot(1, 2, 1, projection="3d", computed_zorder=False)
    spath = stem + "_surface.csv"
    if os.path.exists(spath):
        s = load(spath)
        if len(s["x"]) > 3:
            xs, ys = np.unique(s["x"]), np.unique(s["y"])
            if len(xs) * len(ys) == len(s["x"]):
                Z = s["z"].reshape(len(ys), len(xs))
                X, Y = np.meshgrid(xs, ys)
                ls = LightSource(azdeg=315, altdeg=45)
                rgb = ls.shade(Z, cmap=cm.terrain, vert_exag=1.0, blend_mode="soft")
                ax.plot_surface(X, Y, Z, facecolors=rgb, rstride=1, cstride=1, linewidth=0,
                                antialiased=False, alpha=0.5, shade=False, zorder=1)
    ax.plot(d["p_ref.x"], d["p_ref.y"], d["p_ref.z"] + 0.05, "r--", lw=1.2, label="reference", zorder=3)
    ax.plot(d["p.x"], d["p.y"], d["p.z"] + 0.05, "b-", lw=1.2, label="driven", zorder=4)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="upper left")
    ax.set_title("path on the surface")
    axs = [fig.add_subplot(3, 2, k) for k in (2, 4, 6)]
    axs[0].plot(t, d["speed"], "b-", label="speed (plant)")
    axs[0].plot(t, d["u_ref.v_x"], "r--", label="reference")
    axs[0].set_ylabel("v_x [m/s]")
    axs[0].legend()
    axs[0].set_title(f"speed (mean error {np.mean(d['speed_err']):.3f} m/s)")
    axs[1].plot(t, d["pos_err"], "k-")
    axs[1].set_ylabel("position error [m]")
    axs[1].set_title(f"position error (mean {np.mean(d['pos_err']):.3f} m)")
    axs[2].plot(t, d["yaw_err_deg"], "k-")
    axs[2].set_ylabel("orientation error [deg]")
    axs[2].set_xlabel("t [s]")
    axs[2].set_title(f"orientation error (mean {np.mean(d['yaw_err_deg']):.2f} deg)")
    fig.tight_layout()
    save(fig, stem + "_tracking.png")
    plt.close(fig)


if __name__ == "__main__":
    main()
