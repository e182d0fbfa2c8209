#!/usr/bin/python3
"""The cost of the Python bindings (issue 17, item 3), printed as a table.

1. One control step. The on-manifold MPC for the quadrotor (the paper's weights, the model's
   bounds, dt = 10 ms) closing the loop on its own model along helix-flips. Each step is timed
   twice: from Python around the call (time.perf_counter_ns) and in C++ inside
   OnManifoldMpc::step (StepResult.total_ns, linearize + build + solve + result). The binding's
   overhead of a step is their difference (array checks and conversion, the GIL release, the
   result object with its arrays), taken per step and summarized by the median. Two calls:
   step(x, xd, ud) with the window as NumPy arrays, and step_reference(x, t, ref) with the
   window sampled in C++.
2. One whole simulation: ommpc.sim.quadrotor(...) in this process against the command line
   `ommpc sim quadrotor ... --json` (a process: start-up included) on the same configuration,
   and the C++ loop's own wall time (summary["wall_time_s"]).

The A/B cases alternate in rounds (the VM's speed drifts by 20-30 % over minutes). Pin it:

    PYTHONPATH=build/python taskset -c 1 /usr/bin/python3 bench/python/bench_step.py \\
        --cli build/ommpc
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import ommpc
from ommpc.models import Quadrotor, QuadrotorMpc
from ommpc.reference import QuadrotorReference


def make_loop(N, window_mode, steps):
    model = Quadrotor()
    w = ommpc.models.paper_state_weight()
    mpc = QuadrotorMpc(
        model,
        horizon=N,
        dt=0.01,
        Q=w,
        P=w,
        R=ommpc.models.paper_input_weight(),
        u_min=model.input_lower_bound(),
        u_max=model.input_upper_bound(),
    )
    ref = QuadrotorReference(ommpc.reference.trajectory("helix-flips"), model)
    # the windows are prepared outside the timed call
    windows = [ref.window(i * 0.01, N, 0.01) for i in range(steps)] if window_mode else None

    def run():
        x, _ = ref.sample(0.0)
        x[:3] += (0.1, -0.1, 0.05)
        wall, cpp = np.empty(steps), np.empty(steps)
        clock = time.perf_counter_ns
        for i in range(steps):
            if window_mode:
                xd, ud = windows[i]
                t0 = clock()
                r = mpc.step(x, xd, ud)
                t1 = clock()
            else:
                t0 = clock()
                r = mpc.step_reference(x, i * 0.01, ref)
                t1 = clock()
            wall[i] = t1 - t0
            cpp[i] = r.total_ns
            x = model.step(x, r.u, 0.01)
        mpc.reset()
        return wall, cpp

    return run


def step_table(horizons, steps, rounds):
    print(f"One control step (quadrotor, helix-flips, {steps} steps x {rounds} rounds, medians, us)")
    print("(overhead: the Python call minus OnManifoldMpc::step's own time, per step; for")
    print(" step_reference it includes sampling the window in C++, timed alone below it)")
    print(f"{'call':<34} {'N':>3} {'Python':>9} {'C++ step':>9} {'overhead':>9} {'ovh p90':>8}")
    for N in horizons:
        loops = {"step(x, xd, ud)": make_loop(N, True, steps),
                 "step_reference(x, t, ref)": make_loop(N, False, steps)}
        acc = {k: ([], [], []) for k in loops}
        for _ in range(rounds):  # alternate A, B
            for name, run in loops.items():
                wall, cpp = run()
                acc[name][0].extend(wall[10:])  # the first steps warm the caches
                acc[name][1].extend(cpp[10:])
                acc[name][2].extend((wall - cpp)[10:])
        for name, (wall, cpp, ovh) in acc.items():
            print(f"{name:<34} {N:>3} {np.median(wall) / 1e3:9.2f} {np.median(cpp) / 1e3:9.2f} "
                  f"{np.median(ovh) / 1e3:9.2f} {np.percentile(ovh, 90) / 1e3:8.2f}")
        # what step_reference does besides the step: sampling the N + 1 reference points in C++
        # (outside OnManifoldMpc::step's own timing), i.e. ref.window without its arrays
        ref = QuadrotorReference(ommpc.reference.trajectory("helix-flips"), Quadrotor())
        clock = time.perf_counter_ns
        tw = []
        for i in range(steps):
            t0 = clock()
            ref.window(i * 0.01, N, 0.01)
            tw.append(clock() - t0)
        print(f"{'  (ref.window(t, N, dt) alone)':<34} {N:>3} {np.median(tw) / 1e3:9.2f}")


def sim_table(cli, rounds, trajectory, config):
    print()
    print(f"One simulation ({trajectory}, realistic plant, config {json.dumps(config)}; "
          f"{rounds} rounds, medians, s)")
    cfg_path = os.path.join(os.environ.get("TMPDIR", "/tmp"), "ommpc-bench-sim.yaml")
    with open(cfg_path, "w") as f:
        json.dump(config, f)
    py, py_cpp, cl, cl_cpp = [], [], [], []
    for _ in range(rounds):
        t0 = time.perf_counter()
        s = ommpc.sim.quadrotor(trajectory, config=config, log=False).summary
        py.append(time.perf_counter() - t0)
        py_cpp.append(s["wall_time_s"])
        if cli:
            t0 = time.perf_counter()
            out = subprocess.run([cli, "sim", "quadrotor", "-t", trajectory, "--config", cfg_path,
                                  "--json"], check=True, capture_output=True, text=True).stdout
            cl.append(time.perf_counter() - t0)
            cl_cpp.append(json.loads(out)["wall_time_s"])
    med = statistics.median
    print(f"{'route':<36} {'total':>8} {'C++ loop':>9} {'outside':>8}")
    print(f"{'ommpc.sim.quadrotor (in process)':<36} {med(py):8.3f} {med(py_cpp):9.3f} "
          f"{med(py) - med(py_cpp):8.3f}")
    if cli:
        print(f"{'ommpc sim quadrotor --json (process)':<36} {med(cl):8.3f} {med(cl_cpp):9.3f} "
              f"{med(cl) - med(cl_cpp):8.3f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", default=os.environ.get("OMMPC_CLI"), help="the ommpc executable")
    ap.add_argument("--horizons", default="8,20", help="comma-separated N")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--sim-rounds", type=int, default=5)
    ap.add_argument("--trajectory", default="helix-flips")
    args = ap.parse_args()
    affinity = sorted(os.sched_getaffinity(0))
    print(f"ommpc {ommpc.__version__}, Python {sys.version.split()[0]}, NumPy {np.__version__}, "
          f"CPUs {affinity}")
    step_table([int(n) for n in args.horizons.split(",")], args.steps, args.rounds)
    sim_table(args.cli, args.sim_rounds, args.trajectory, {"sim": {"settle": 0.5}})


if __name__ == "__main__":
    main()
