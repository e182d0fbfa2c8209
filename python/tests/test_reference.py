"""References: the library, min-snap, flatness windows, paths."""

import numpy as np
import pytest

import ommpc
from ommpc.reference import QuadrotorReference


def test_library():
    names = ommpc.reference.names()
    assert "helix-flips" in names and "hover" in names
    t = ommpc.reference.trajectory("helix-flips")
    assert t.name == "helix-flips" and t.duration > 1
    f = t.evaluate(1.5)
    assert set(f) == {"p", "v", "a", "j", "s", "heading", "heading_rate"}
    times = np.linspace(0, t.duration, 50)
    S = t.sample(times)
    np.testing.assert_array_equal(S["p"][7], t.evaluate(times[7])["p"])
    # v is the derivative of p
    h = 1e-5
    dp = (t.evaluate(2.0 + h)["p"] - t.evaluate(2.0 - h)["p"]) / (2 * h)
    np.testing.assert_allclose(dp, t.evaluate(2.0)["v"], atol=1e-6)


def test_min_snap_through_waypoints():
    wp = np.array([[0, 0, 1], [1, 0, 1.5], [1, 1, 1], [0, 1, 1.0]])
    t = ommpc.reference.min_snap(wp, max_speed=2.0)
    assert isinstance(t, ommpc.reference.MinSnapTrajectory)
    times = t.waypoint_times
    assert len(times) == 4 and times[0] == 0 and t.duration == pytest.approx(times[-1])
    for w, ti in zip(wp, times):
        np.testing.assert_allclose(t.evaluate(ti)["p"], w, atol=1e-9)
    np.testing.assert_allclose(t.evaluate(0)["v"], 0, atol=1e-12)
    assert t.peak_speed <= 2.0 + 1e-6
    fixed = ommpc.reference.min_snap(wp, duration=8.0)
    assert fixed.duration == pytest.approx(8.0)


def test_trajectory_file_round_trip(tmp_path):
    t = ommpc.reference.trajectory("helix-flips")
    f = tmp_path / "helix.csv"
    t.write(str(f), 0.01)
    u = ommpc.reference.read_trajectory_file(str(f))
    assert u.duration == pytest.approx(t.duration, abs=0.01)
    np.testing.assert_allclose(u.evaluate(3.0)["p"], t.evaluate(3.0)["p"], atol=1e-6)
    v = ommpc.reference.trajectory(str(f))
    np.testing.assert_allclose(v.evaluate(3.0)["p"], u.evaluate(3.0)["p"])


def test_window_is_samples():
    model = ommpc.models.Quadrotor()
    ref = QuadrotorReference(ommpc.reference.trajectory("helix-flips"), model)
    xd, ud = ref.window(1.0, 8, 0.01)
    assert xd.shape == (9, 10) and ud.shape == (8, 4)
    x, u = ref.sample(1.0 + 3 * 0.01)
    np.testing.assert_array_equal(xd[3], x)
    np.testing.assert_array_equal(ud[3], u)
    X, U = ref.sample_many(1.0 + 0.01 * np.arange(9))
    np.testing.assert_array_equal(X, xd)
    np.testing.assert_allclose(np.linalg.norm(xd[:, 6:], axis=1), 1.0, atol=1e-14)
    # hover at the start: thrust = g
    _, u0 = ref.sample(0.0)
    assert u0[0] == pytest.approx(9.81)


def test_paths():
    p = ommpc.reference.path("figure-eight")
    assert p.closed and p.length > 10
    e = p.evaluate(1.0)
    assert np.linalg.norm(e["tangent"]) == pytest.approx(1.0)
    q = ommpc.reference.Path2d([[0, 0], [5, 0], [5, 5]], closed=False)
    assert q.length > 10
    g = ommpc.models.GroundVehicle("plane")
    ref = ommpc.reference.GroundVehicleReference(q, g, 1.0)
    x, u = ref.sample(0.0)
    assert u[0] == pytest.approx(1.0)
    xd, ud = ref.window(0.5, 5, 0.1)
    assert xd.shape == (6, 3) and ud.shape == (5, 2)
