#!/usr/bin/python3
"""Drive the on-manifold MPC from your own simulator: here a quadrotor plant written in NumPy
(first-order body-rate and thrust lags, linear drag, a constant wind, integrated at 1 kHz),
controlled at 100 Hz by ommpc.models.QuadrotorMpc along a min-snap trajectory through
waypoints. The controller sees the plant's state; the plant is nothing of ommpc's.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/own_plant_loop.py
"""

import numpy as np

import ommpc
from ommpc.manifold import SO3
from ommpc.models import Quadrotor, QuadrotorMpc
from ommpc.reference import QuadrotorReference

G = np.array([0.0, 0.0, -9.81])


class MyQuadrotor:
    """Rigid body with lagged thrust and rates, drag and wind (ENU world, FLU body)."""

    def __init__(self, x0, tau_rate=0.03, tau_thrust=0.02, drag=0.3, wind=(1.0, 0.0, 0.0)):
        self.p, self.v, self.q = x0[:3].copy(), x0[3:6].copy(), x0[6:].copy()
        self.w = np.zeros(3)
        self.a_t = 9.81
        self.tau_rate, self.tau_thrust, self.drag = tau_rate, tau_thrust, drag
        self.wind = np.asarray(wind, float)

    def state(self):
        """What the controller measures: (p, v, quaternion w x y z)."""
        return np.concatenate([self.p, self.v, self.q])

    def advance(self, u, dt, substeps=10):
        h = dt / substeps
        for _ in range(substeps):
            self.a_t += (u[0] - self.a_t) * h / self.tau_thrust
            self.w += (u[1:] - self.w) * h / self.tau_rate
            R = SO3.matrix(self.q)
            acc = G + self.a_t * R[:, 2] - self.drag * (self.v - self.wind)
            self.p = self.p + h * self.v + 0.5 * h * h * acc
            self.v = self.v + h * acc
            self.q = SO3.oplus(self.q, h * self.w)


def main():
    waypoints = [[0, 0, 1], [3, 0, 2], [3, 3, 1.5], [0, 3, 1], [0, 0, 1]]
    traj = ommpc.reference.min_snap(waypoints, max_speed=3.0)
    model = Quadrotor()
    ref = QuadrotorReference(traj, model)
    w = ommpc.models.paper_state_weight()
    mpc = QuadrotorMpc(model, horizon=20, dt=0.01, Q=w, P=w, R=ommpc.models.paper_input_weight(),
                       u_min=model.input_lower_bound(), u_max=model.input_upper_bound(),
                       discretization="midpoint")
    x0, _ = ref.sample(0.0)
    plant = MyQuadrotor(x0)
    dt = 0.01
    errors, solve_us = [], []
    for k in range(int(traj.duration / dt) + 50):
        t = k * dt
        r = mpc.step_reference(plant.state(), t, ref)
        if not r.ok:
            print(f"t = {t:.2f} s: {r.status} ({r.message}), safe command used")
        plant.advance(r.u, dt)
        xr, _ = ref.sample(t + dt)
        errors.append(np.linalg.norm(plant.p - xr[:3]))
        solve_us.append(r.total_ns / 1e3)
    errors = np.array(errors)
    print(f"min-snap through {len(waypoints)} waypoints, {traj.duration:.1f} s, your plant "
          f"(lags, drag, 1 m/s wind): position error mean {100 * errors.mean():.1f} cm, "
          f"max {100 * errors.max():.1f} cm; MPC step median {np.median(solve_us):.0f} us")


if __name__ == "__main__":
    main()
