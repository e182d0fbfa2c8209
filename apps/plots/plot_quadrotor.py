"""Figures of an `ommpc sim quadrotor` log (CSV), in the manner of the paper's Figs. 7 and 8.

usage: python3 plot_quadrotor.py LOG.csv
writes LOG_tracking.png (3-D path, position, position error, attitude, control efforts) and
LOG_timing.png (error against speed; computation time per control cycle) beside the log.
"""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_common import load, save  # noqa: E402  (inlined by apps/embed_scripts.cmake)


def euler_zyx_deg(qw, qx, qy, qz):
    roll = np.arctan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    pitch = np.arcsin(np.clip(2 * (qw * qy - qz * qx), -1.0, 1.0))
    yaw = np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    return np.degrees(roll), np.degrees(pitch), np.degrees(yaw)


def main():
    path = sys.argv[1]
    d = load(path)
    t = d["t"]
    stem = os.path.splitext(path)[0]
    name = os.path.basename(stem)
    g = 9.81

    fig = plt.figure(figsize=(18, 9))
    fig.suptitle(f"{name}: on-manifold MPC (solid: state, dashed: reference/command)")
    ax = fig.add_subplot(2, 3, 1, projection="3d")
    ax.plot(d["p.x"], d["p.y"], d["p.z"], "b-", lw=1.2, label="flown")
    ax.plot(d["p_ref.x"], d["p_ref.y"], d["p_ref.z"], "r--", lw=1.0, label="reference")
    # equal scale on the three axes (a circle must look like one)
    pts = np.vstack([np.concatenate([d["p." + c], d["p_ref." + c]]) for c in "xyz"])
    mid = 0.5 * (pts.max(axis=1) + pts.min(axis=1))
    half = 0.5 * max(float(np.max(pts.max(axis=1) - pts.min(axis=1))), 0.1)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="upper left")
    ax.set_title("3-D path")

    ax = fig.add_subplot(2, 3, 2)
    for c, col in zip("xyz", ("tab:blue", "tab:orange", "tab:green")):
        ax.plot(t, d["p." + c], "-", color=col, label=c)
        ax.plot(t, d["p_ref." + c], "--", color=col, lw=0.9)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position [m]")
    ax.legend()
    ax.set_title("position")

    ax = fig.add_subplot(2, 3, 3)
    for c, col in zip("xyz", ("tab:blue", "tab:orange", "tab:green")):
        ax.plot(t, d["p." + c] - d["p_ref." + c], "-", color=col, label=c)
    ax.plot(t, d["pos_err"], "k-", lw=1.2, label="|e|")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position error [m]")
    ax.legend()
    ax.set_title(f"position error (mean {np.mean(d['pos_err']):.3f} m)")

    ax = fig.add_subplot(2, 3, 4)
    e = euler_zyx_deg(d["R.qw"], d["R.qx"], d["R.qy"], d["R.qz"])
    er = euler_zyx_deg(d["R_ref.qw"], d["R_ref.qx"], d["R_ref.qy"], d["R_ref.qz"])
    for lab, a, b, col in zip(("roll", "pitch", "yaw"), e, er, ("tab:blue", "tab:orange", "tab:green")):
        ax.plot(t, a, "-", color=col, label=lab)
        ax.plot(t, b, "--", color=col, lw=0.9)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("ZYX Euler angles [deg]")
    ax.legend()
    ax.set_title(f"attitude (geodesic error mean {np.mean(d['att_err_deg']):.2f} deg)")

    ax = fig.add_subplot(2, 3, 5)
    ax.plot(t, d["thrust_actual"] / g, "b-", label="thrust (plant)")
    ax.plot(t, d["u.a_T"] / g, "r--", lw=0.9, label="thrust (command)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("thrust [g]")
    ax2 = ax.twinx()
    rate = np.degrees(np.sqrt(d["omega.x"] ** 2 + d["omega.y"] ** 2 + d["omega.z"] ** 2))
    rcmd = np.degrees(np.sqrt(d["u.wx"] ** 2 + d["u.wy"] ** 2 + d["u.wz"] ** 2))
    ax2.plot(t, rate, "g-", lw=0.8, label="|ω| (plant)")
    ax2.plot(t, rcmd, "m--", lw=0.8, label="|ω| (command)")
    ax2.set_ylabel("body rate [deg/s]")
    lines = ax.get_lines() + ax2.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], loc="upper left", fontsize=8)
    ax.set_title("control efforts")

    ax = fig.add_subplot(2, 3, 6)
    ax.semilogy(t, d["solve_us"], "k.", ms=2)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("control step [µs] (log scale)")
    ax.set_title(f"computation (median {np.median(d['solve_us']):.1f} µs)")
    fig.tight_layout()
    save(fig, stem + "_tracking.png")
    plt.close(fig)

    fig, axs = plt.subplots(1, 2, figsize=(14, 4.5))
    speed = np.sqrt(d["v.x"] ** 2 + d["v.y"] ** 2 + d["v.z"] ** 2)
    ax = axs[0]
    ax.plot(t, d["pos_err"], "b-", label="position error [m]")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position error [m]", color="b")
    ax2 = ax.twinx()
    ax2.plot(t, speed, "r-", lw=0.9, label="speed [m/s]")
    ax2.set_ylabel("speed [m/s]", color="r")
    ax.set_title("tracking error and speed")
    ax = axs[1]
    ax.semilogy(t, d["solve_us"], "k-", lw=0.6)
    ax.axhline(np.mean(d["solve_us"]), color="r", ls="--", label=f"mean {np.mean(d['solve_us']):.1f} µs")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("time per control cycle [µs] (log scale)")
    ax.legend()
    ax.set_title("computation time per control cycle")
    fig.tight_layout()
    save(fig, stem + "_timing.png")
    plt.close(fig)
    if not math.isfinite(float(np.sum(d["pos_err"]))):
        sys.exit("non-finite values in " + path)


if __name__ == "__main__":
    main()
