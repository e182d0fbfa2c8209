"""The controller driven from Python equals the controller run in C++ on the same inputs."""

import numpy as np
import pytest

import ommpc
from ommpc import _ommpc
from ommpc.models import GroundVehicle, GroundVehicleMpc, Quadrotor, QuadrotorMpc
from ommpc.reference import GroundVehicleReference, QuadrotorReference

from gil import longest_main_thread_stall, machine_is_idle, parallel_speedup

N, DT, STEPS = 8, 0.01, 150
OFFSET = np.array([0.2, -0.1, 0.05])


def python_loop(trajectory, reference_mode, discretization="euler"):
    model = Quadrotor()
    mpc = QuadrotorMpc(
        model,
        horizon=N,
        dt=DT,
        Q=ommpc.models.paper_state_weight(),
        P=ommpc.models.paper_state_weight(),
        R=ommpc.models.paper_input_weight(),
        u_min=model.input_lower_bound(),
        u_max=model.input_upper_bound(),
        discretization=discretization,
    )
    ref = QuadrotorReference(ommpc.reference.trajectory(trajectory), model)
    x, _ = ref.sample(0.0)
    x[:3] += OFFSET
    U, X = [], [x]
    for i in range(STEPS):
        t = i * DT
        if reference_mode:
            r = mpc.step_reference(x, t, ref)
        else:
            xd, ud = ref.window(t, N, DT)
            r = mpc.step(x, xd, ud)
        U.append(r.u.copy())
        x = model.step(x, r.u, DT)
        X.append(x)
    return np.array(U), np.array(X), r.predicted.copy()


@pytest.mark.parametrize("reference_mode", [False, True])
def test_closed_loop_equals_cpp(reference_mode):
    U, X, P = python_loop("helix-flips", reference_mode)
    Uc, Xc, Pc = _ommpc._testing.quadrotor_closed_loop(
        "helix-flips", N, DT, STEPS, OFFSET, reference_mode
    )
    # the state crosses the binding as (w, x, y, z) and is renormalized on the way in: equal to
    # round-off, and in practice bit for bit
    assert np.abs(U - Uc).max() <= 1e-12
    assert np.abs(X - Xc).max() <= 1e-12
    assert np.abs(P - Pc).max() <= 1e-12
    # and the loop is not trivial: the offset is corrected, the commands vary
    assert np.linalg.norm(X[-1, :3] - X[0, :3]) > 0.1
    assert U[:, 0].std() > 0.1


def test_midpoint_equals_cpp():
    U, X, _ = python_loop("accelerating-circle", False, "midpoint")
    Uc, Xc, _ = _ommpc._testing.quadrotor_closed_loop(
        "accelerating-circle", N, DT, STEPS, OFFSET, False, "midpoint"
    )
    assert np.abs(U - Uc).max() <= 1e-12


def test_step_result_fields():
    model = Quadrotor()
    mpc = QuadrotorMpc(model, horizon=N, u_min=model.input_lower_bound(), u_max=model.input_upper_bound())
    ref = QuadrotorReference(ommpc.reference.trajectory("helix-flips"), model)
    x, _ = ref.sample(0.0)
    r = mpc.step_reference(x, 0.0, ref)
    assert r.status == "Solved" and r.ok and not r.fallback
    assert r.iterations >= 1 and r.sqp_iterations == 1
    assert r.total_ns >= r.solve_ns > 0
    assert set(r.timing) == {"linearize_ns", "build_ns", "solve_ns", "total_ns"}
    assert r.predicted.shape == (N + 1, 10) and r.plan.shape == (N, 4)
    np.testing.assert_array_equal(r.plan[0].clip(model.input_lower_bound(), model.input_upper_bound()), r.u)
    np.testing.assert_allclose(np.linalg.norm(r.predicted[:, 6:], axis=1), 1.0, atol=1e-14)
    assert "StepResult" in repr(r)
    assert mpc.horizon == N and mpc.dt == 0.01 and mpc.jacobian_method == "analytic"


def test_ground_vehicle_tracks():
    g = GroundVehicle("hills")
    mpc = GroundVehicleMpc(g, horizon=20, dt=0.02, Q=[10, 10, 10], R=[0.5, 0.5])
    ref = GroundVehicleReference(ommpc.reference.path("figure-eight"), g, 2.4)
    x, _ = ref.sample(0.0)
    x = x + np.array([0.3, -0.2, 0.1])
    for i in range(150):
        r = mpc.step_reference(x, i * 0.02, ref)
        assert r.ok
        x = g.step(x, r.u, 0.02)
    xr, _ = ref.sample(150 * 0.02)
    assert np.linalg.norm(x[:2] - xr[:2]) < 0.05


def _steps(n=1000):
    model = Quadrotor()
    ref = QuadrotorReference(ommpc.reference.trajectory("helix-flips"), model)
    mpc = QuadrotorMpc(model, horizon=40, u_min=model.input_lower_bound(), u_max=model.input_upper_bound())
    x, _ = ref.sample(0.0)

    def run():
        for i in range(n):
            mpc.step_reference(x, i * 0.01, ref)

    return run


def test_gil_released_during_steps():
    """While a thread steps a controller, the main thread keeps running Python."""
    gap, span = longest_main_thread_stall(_steps())
    assert span > 0.05
    assert gap < 0.25 * span, (gap, span)


def test_two_controllers_in_threads_beat_serial():
    """Two MPCs stepping in two threads finish in less than the serial time (2 cores)."""
    if not machine_is_idle():
        pytest.skip("needs two idle cores")
    # two controllers: one controller's steps are serialized by its lock
    serial, parallel = parallel_speedup(_steps(), _steps())
    assert parallel < 0.8 * serial, (parallel, serial)


def test_one_controller_shared_by_threads_does_not_deadlock():
    """The controller's lock is taken with the GIL released: two threads stepping one MPC (and a
    third resetting it) all finish (this hung before: a thread waiting for the lock held the GIL
    that the thread holding the lock needed back). A hang here ends in CTest's timeout."""
    import threading

    quad = Quadrotor()
    mpc = QuadrotorMpc(quad)
    ref = QuadrotorReference(ommpc.reference.trajectory("helix-flips"), quad)
    x, _ = ref.sample(0.0)
    xd, ud = ref.window(0.0, mpc.horizon, 0.01)
    results = []

    def stepping():
        for _ in range(300):
            results.append(mpc.step(x, xd, ud).ok)

    def resetting():
        for _ in range(300):
            mpc.reset()

    threads = [threading.Thread(target=f) for f in (stepping, stepping, resetting)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 600 and all(results)
