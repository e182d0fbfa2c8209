#!/usr/bin/python3
"""Tune two weights of the MPC by a grid search: the position weight of Q (= P) and the
body-rate weight of R, on the realistic quadrotor, scored by the mean position error over two
trajectories and two seeds. Every run is `ommpc sim quadrotor` with a configuration dict.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/grid_search.py

The simulations run on a thread pool: each one releases the GIL, so the pool uses every core.
"""

import itertools
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import ommpc

TRAJECTORIES = ["helix-flips", "accelerating-circle"]
SEEDS = [1, 2]
POSITION_WEIGHTS = [3000.0, 15000.0, 60000.0]  # Q, P entries for δp (the paper: 15000)
RATE_WEIGHTS = [0.15, 0.6, 2.4]  # R entries for δω (the paper: 0.6)


def config(qp, rw):
    q = [qp] * 3 + [40.0] * 3 + [80.0] * 3
    return {"mpc": {"weights": "custom", "q": q, "p": q, "r": [0.5, rw, rw, rw]}}


def score(qp, rw):
    errors, failures = [], 0
    for traj, seed in itertools.product(TRAJECTORIES, SEEDS):
        s = ommpc.sim.quadrotor(traj, plant="realistic", seed=seed, config=config(qp, rw), log=False).summary
        errors.append(s["pos_err_mean_m"])
        failures += s["diverged"] or s["solver_failures"] > 0
    return float(np.mean(errors)), failures


def main():
    grid = list(itertools.product(POSITION_WEIGHTS, RATE_WEIGHTS))
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        results = list(pool.map(lambda g: score(*g), grid))
    print(f"mean position error (cm) over {TRAJECTORIES} x seeds {SEEDS}; rows: Q_p, columns: R_w")
    corner = "Q_p / R_w"
    print(f"{corner:>10}" + "".join(f"{rw:>9}" for rw in RATE_WEIGHTS))
    for qp in POSITION_WEIGHTS:
        row = [results[grid.index((qp, rw))] for rw in RATE_WEIGHTS]
        print(f"{qp:>10.0f}" + "".join(f"{100 * e:8.2f}{'F' if f else ' '}" for e, f in row))
    best = min(range(len(grid)), key=lambda i: (results[i][1], results[i][0]))
    print(f"best: Q_p = {grid[best][0]:.0f}, R_w = {grid[best][1]} "
          f"({100 * results[best][0]:.2f} cm; F: a run diverged or the solver failed)")


if __name__ == "__main__":
    main()
