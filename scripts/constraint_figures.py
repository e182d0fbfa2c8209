#!/usr/bin/python3
"""The figures of docs/constraints.md: each constraint scenario flown with and without its
constraints on the realistic plant (seed 1), from the example configurations.

    scripts/constraint_figures.py [--ommpc build/ommpc] [--out docs/img]

Runs `ommpc sim` six times (about a minute) and writes constraints-pillar.png,
constraints-tilt.png and constraints-road.png.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
EX = os.path.join(ROOT, "examples", "constraints")
COLOURS = {"constrained": "#1f77b4", "unconstrained": "#d62728", "reference": "#555555"}


def run(ommpc, args, out):
    subprocess.run([ommpc, "sim", *args, "--quiet", "--out", out], check=True,
                   stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    logs = [n for n in os.listdir(out) if n.endswith(".csv") and not n.endswith("_surface.csv")]
    with open(os.path.join(out, logs[0])) as f:
        rows = list(csv.DictReader(f))
    return summary, rows


def col(rows, key):
    return [float(r[key]) for r in rows]


def tilt_deg(r):
    qx, qy = float(r["R.qx"]), float(r["R.qy"])
    return math.degrees(math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (qx * qx + qy * qy)))))


def style(ax):
    ax.grid(True, alpha=0.3)
    ax.tick_params(labelsize=11)


def pillar(ommpc, tmp, out):
    cfg = os.path.join(EX, "pillar.yaml")
    traj = os.path.join(EX, "helix.csv")
    s, c = run(ommpc, ["quadrotor", "--trajectory", traj, "--config", cfg],
               os.path.join(tmp, "pillar"))
    free = os.path.join(tmp, "pillar-free.yaml")  # the same MPC, without the constraints
    with open(free, "w") as fh:
        fh.write("mpc:\n  horizon: 40\n  dt: 0.025\n")
    f_s, f = run(ommpc, ["quadrotor", "--trajectory", traj, "--config", free],
                 os.path.join(tmp, "pillar-free"))
    cx, cy, r, margin = 0.0, 1.55, 0.25, 0.1
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 5.6), gridspec_kw={"width_ratios": [1.1, 1]})
    ax.plot(col(c, "p_ref.x"), col(c, "p_ref.y"), "--", color=COLOURS["reference"], lw=1.2,
            label="reference")
    ax.plot(col(f, "p.x"), col(f, "p.y"), color=COLOURS["unconstrained"], lw=1.4,
            label="without the constraint")
    ax.plot(col(c, "p.x"), col(c, "p.y"), color=COLOURS["constrained"], lw=1.8,
            label="with it (tilt <= 35 deg too)")
    ax.add_patch(plt.Circle((cx, cy), r, color="0.35", alpha=0.8, label="pillar, r = 0.25 m"))
    ax.add_patch(plt.Circle((cx, cy), r + margin, fill=False, ls=":", color="0.2",
                            label="MPC margin 0.1 m"))
    ax.set_xlim(-0.9, 0.9)
    ax.set_ylim(0.9, 2.0)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)", fontsize=12)
    ax.set_ylabel("y (m)", fontsize=12)
    ax.set_title("helix past a pillar (top view, near the pillar)", fontsize=13)
    ax.legend(fontsize=10, loc="lower center", ncol=2, framealpha=0.95)
    style(ax)
    t = col(c, "t")
    clr_c = [math.hypot(x - cx, y - cy) - r for x, y in zip(col(c, "p.x"), col(c, "p.y"))]
    clr_f = [math.hypot(x - cx, y - cy) - r for x, y in zip(col(f, "p.x"), col(f, "p.y"))]
    ax2.plot(col(f, "t"), clr_f, color=COLOURS["unconstrained"], lw=1.4,
             label="without the constraint")
    ax2.plot(t, clr_c, color=COLOURS["constrained"], lw=1.8,
             label="with it: min %.3f m" % s["min_clearance_m"])
    ax2.axhline(0.0, color="k", lw=1.0)
    ax2.set_ylim(-0.35, 1.0)
    ax2.set_xlabel("t (s)", fontsize=12)
    ax2.set_ylabel("clearance to the pillar (m)", fontsize=12)
    ax2.set_title("clearance (< 0: inside the pillar)", fontsize=13)
    ax2.legend(fontsize=10, loc="upper right", framealpha=0.95)
    style(ax2)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "constraints-pillar.png"), dpi=90)
    plt.close(fig)
    return s, f_s


def tilt(ommpc, tmp, out):
    s, c = run(ommpc, ["quadrotor", "--trajectory", "min-snap", "--config",
                       os.path.join(EX, "tilt.yaml")], os.path.join(tmp, "tilt"))
    f_s, f = run(ommpc, ["quadrotor", "--trajectory", "min-snap"], os.path.join(tmp, "tilt-free"))
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
    ax.plot(col(f, "t"), [tilt_deg(r) for r in f], color=COLOURS["unconstrained"], lw=1.4,
            label="without: max %.1f deg" % f_s["max_tilt_deg"])
    ax.plot(col(c, "t"), [tilt_deg(r) for r in c], color=COLOURS["constrained"], lw=1.8,
            label="tilt <= 30 deg: max %.1f deg" % s["max_tilt_deg"])
    ax.axhline(30.0, color="k", ls=":", lw=1.2)
    ax.set_ylabel("tilt of the thrust axis (deg)", fontsize=12)
    ax.set_title("min-snap with a 30 deg tilt cone and rate-limited commands", fontsize=13)
    ax.legend(fontsize=10, loc="upper right", framealpha=0.95)
    style(ax)
    ax2.plot(col(f, "t"), col(f, "u.a_T"), color=COLOURS["unconstrained"], lw=1.2,
             label="thrust command, without")
    ax2.plot(col(c, "t"), col(c, "u.a_T"), color=COLOURS["constrained"], lw=1.6,
             label="with (|d a_T/dt| <= 100 m/s^3)")
    ax2.set_xlabel("t (s)", fontsize=12)
    ax2.set_ylabel("a_T command (m/s^2)", fontsize=12)
    ax2.legend(fontsize=10, loc="upper right", framealpha=0.95)
    style(ax2)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "constraints-tilt.png"), dpi=90)
    plt.close(fig)
    return s, f_s


def road(ommpc, tmp, out):
    cfg = os.path.join(EX, "road.yaml")
    s, c = run(ommpc, ["ugv", "--surface", "road", "--path", "road-loop", "--config", cfg],
               os.path.join(tmp, "road"))
    free = os.path.join(tmp, "road-free.yaml")
    with open(free, "w") as fh:
        fh.write("mpc:\n  speed_max: 10.0\n  yaw_rate_max: 3.0\nsim:\n  speed: 3.0\n")
    f_s, f = run(ommpc, ["ugv", "--surface", "road", "--path", "road-loop", "--config", free],
                 os.path.join(tmp, "road-free"))
    fig, ax = plt.subplots(figsize=(11, 4.5))
    def lat(rows, window=25):  # the noisy command's envelope: running max over 0.5 s
        a = [abs(float(r["u.v_x"]) * float(r["u.w_z"])) for r in rows]
        return [max(a[max(0, i - window + 1):i + 1]) for i in range(len(a))]

    ax.plot(col(f, "t"), lat(f), color=COLOURS["unconstrained"], lw=1.2,
            label="without (plant: max %.2f m/s^2)" % f_s["max_lateral_accel_mps2"])
    ax.plot(col(c, "t"), lat(c), color=COLOURS["constrained"], lw=1.6,
            label="|v w| <= 0.8 m/s^2 (plant: max %.2f m/s^2)" % s["max_lateral_accel_mps2"])
    ax.axhline(0.8, color="k", ls=":", lw=1.2)
    ax.set_ylim(0.0, 1.6)
    ax.set_xlabel("t (s)", fontsize=12)
    ax.set_ylabel("|v_x w_z| of the command,\n0.5 s running max (m/s^2)", fontsize=12)
    ax.set_title("road loop at 3 m/s with a lateral-acceleration limit", fontsize=13)
    ax.legend(fontsize=10, loc="lower right", framealpha=0.95)
    style(ax)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "constraints-road.png"), dpi=90)
    plt.close(fig)
    return s, f_s


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ommpc", default=os.path.join(ROOT, "build", "ommpc"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "img"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for name, fn in (("pillar", pillar), ("tilt", tilt), ("road", road)):
            s, f = fn(a.ommpc, tmp, a.out)
            keys = [k for k in ("pos_err_mean_m", "max_tilt_deg", "min_clearance_m",
                                "max_lateral_accel_mps2", "rate_limit_ratio_max",
                                "step_us_median", "step_us_p99") if k in s]
            print(name, {k: round(s[k], 4) for k in keys},
                  "| without:", {k: round(f[k], 4) for k in keys if k in f})


if __name__ == "__main__":
    main()
