#!/usr/bin/python3
"""Fly the on-manifold MPC along a trajectory of the library on the realistic simulated
quadrotor and plot the flight (position against the reference, errors, commands).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/fly_and_plot.py [TRAJECTORY] [OUT.png]

(without PYTHONPATH once the package is installed: README, "Python").
"""

import sys

import matplotlib

matplotlib.use("Agg")  # files, no display needed
import matplotlib.pyplot as plt  # noqa: E402

import ommpc  # noqa: E402


def main():
    trajectory = sys.argv[1] if len(sys.argv) > 1 else "helix-flips"
    out = sys.argv[2] if len(sys.argv) > 2 else f"{trajectory}.png"
    summary, log = ommpc.sim.quadrotor(trajectory, plant="realistic", seed=1)
    print(f"{summary['trajectory']}: mean position error {summary['pos_err_mean_m']:.4f} m, "
          f"max {summary['pos_err_max_m']:.4f} m, mean attitude error "
          f"{summary['att_err_mean_deg']:.2f} deg, roll turned {summary['roll_turn_deg']:.0f} deg")

    t = log["t"]
    fig = plt.figure(figsize=(11, 7))
    ax = fig.add_subplot(2, 2, 1, projection="3d")
    ax.plot(*log["p_ref"].T, "k--", lw=1, label="reference")
    ax.plot(*log["p"].T, lw=1, label="flown")
    ax.set_xlabel("x, m")
    ax.set_ylabel("y, m")
    ax.set_zlabel("z, m")
    ax.legend()
    ax = fig.add_subplot(2, 2, 2)
    ax.plot(t, 100 * log["pos_err"])
    ax.set_ylabel("position error, cm")
    ax2 = ax.twinx()
    ax2.plot(t, log["att_err_deg"], "C1", lw=0.8)
    ax2.set_ylabel("attitude error, deg", color="C1")
    ax = fig.add_subplot(2, 2, 3)
    ax.plot(t, log["u"][:, 0], label="a_T command")
    ax.plot(t, log["u_ref"][:, 0], "k--", lw=0.8, label="a_T reference")
    ax.set_xlabel("t, s")
    ax.set_ylabel("m/s²")
    ax.legend()
    ax = fig.add_subplot(2, 2, 4)
    for i, name in enumerate("xyz"):
        ax.plot(t, log["u"][:, 1 + i], lw=0.8, label=f"ω_{name}")
    ax.set_xlabel("t, s")
    ax.set_ylabel("body rate command, rad/s")
    ax.legend()
    fig.suptitle(f"{trajectory}, realistic plant: mean error {100 * summary['pos_err_mean_m']:.1f} cm")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"figure written to {out}")


if __name__ == "__main__":
    main()
