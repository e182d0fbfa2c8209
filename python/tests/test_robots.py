"""The pendulum and the slung load: models, MPC, and simulations equal to the command line."""

import json

import numpy as np
import pytest

import ommpc
from ommpc.models import Pendulum, PendulumMpc, SlungLoad, SlungLoadMpc

TIMING_KEYS = {"wall_time_s", "step_us_median", "step_us_p99", "step_us_max"}


def strip(summary):
    return {k: v for k, v in summary.items() if k not in TIMING_KEYS}


def test_pendulum_mpc_reaches_the_reference():
    model = Pendulum(9.81)
    mpc = PendulumMpc(model, horizon=20, dt=0.02, Q=[50, 50, 1, 1, 1], R=[0.1, 0.1, 0.1])
    xr = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])  # upright, at rest
    ur = model.input_for(xr[:3], np.zeros(3))
    x = np.array([np.sin(0.5), 0.0, np.cos(0.5), 0.0, 0.0, 0.0])
    for _ in range(150):
        r = mpc.step(x, np.tile(xr, (21, 1)), np.tile(ur, (20, 1)))
        assert r.ok
        x = model.step(x, r.u, 0.02)
    assert np.linalg.norm(model.boxminus(x, xr)) < 1e-2
    with pytest.raises(ommpc.NotOnManifoldError, match="^x: UnitVector3::fromVector: norm is 2"):
        mpc.step(2 * x, np.tile(xr, (21, 1)), np.tile(ur, (20, 1)))


def test_slung_load_model():
    model = SlungLoad()
    x = np.zeros(16)
    x[6] = 1.0  # level quadrotor
    x[10:13] = [0, 0, -1.0]  # the load hangs below
    hover = (1.0 + 0.4) * 9.81 / 1.0  # a_T holding both
    f = model.flow(x, [hover, 0, 0, 0])
    np.testing.assert_allclose(f[3:6], 0.0, atol=1e-12)  # the load does not accelerate
    mpc = SlungLoadMpc(model, horizon=5)
    r = mpc.step(x, np.tile(x, (6, 1)), np.tile([hover, 0, 0, 0], (5, 1)))
    assert r.ok and r.predicted.shape == (6, 16)
    np.testing.assert_allclose(r.u, [hover, 0, 0, 0], atol=1e-6)


def test_pendulum_summary_equals_cli(cli):
    r = cli("sim", "pendulum", "--seed", "2", "--json")
    expected = json.loads(r.stdout)
    got = ommpc.sim.pendulum(seed=2)
    assert set(got.summary) == set(expected)
    assert strip(got.summary) == strip(expected)
    assert got.log["t"].shape[0] > 10


def test_slung_load_summaries_equal_cli(cli):
    r = cli("sim", "slung-load", "--plant", "ideal", "--json")
    expected = json.loads(r.stdout)
    got = ommpc.sim.slung_load(plant="ideal", log=False)
    assert len(got) == len(expected)
    for g, e in zip(got, expected):
        assert strip(g.summary) == strip(e)


def test_rate_loop_model_lags_the_command():
    quad = ommpc.models.Quadrotor()
    model = ommpc.models.QuadrotorRateLoop(quad, tau_rate=0.05, tau_thrust=0.02)
    x = np.zeros(14)
    x[6] = 1.0
    x[13] = 9.81
    u = np.array([9.81, 1.0, 0.0, 0.0])
    f = model.flow(x, u)
    assert f[9] == pytest.approx(1.0 / 0.05)  # dw/dt = (w_cmd - w) / tau_rate
    yawed = ommpc.models.QuadrotorRateLoop(quad, tau_rate=0.05, tau_yaw=0.2)
    fy = yawed.flow(x, np.array([9.81, 1.0, 0.0, 1.0]))
    assert fy[9] == pytest.approx(1.0 / 0.05) and fy[11] == pytest.approx(1.0 / 0.2)
    np.testing.assert_allclose(f[3:6], 0.0, atol=1e-12)  # hovering thrust
    mpc = ommpc.models.QuadrotorRateLoopMpc(model, horizon=6, u_min=quad.input_lower_bound(),
                                            u_max=quad.input_upper_bound())
    xd = np.tile(x, (7, 1))
    ud = np.tile([9.81, 0, 0, 0], (6, 1))
    x0 = x.copy()
    x0[2] = -0.1  # 10 cm low: climb
    r = mpc.step(x0, xd, ud)
    assert r.ok and r.u[0] > 9.81 and r.predicted.shape == (7, 14)
