"""Arrays of the wrong shape or dtype give a clear TypeError / ValueError, never a crash."""

import numpy as np
import pytest

import ommpc
from ommpc.manifold import S2, SO3, Surface
from ommpc.models import GroundVehicle, GroundVehicleMpc, Quadrotor, QuadrotorMpc


@pytest.fixture(scope="module")
def quad():
    q = Quadrotor()
    mpc = QuadrotorMpc(q, horizon=4)
    x = q.state()
    return q, mpc, x, np.tile(x, (5, 1)), np.tile(q.hover_input(), (4, 1))


def test_lists_and_ints_are_accepted(quad):
    q, mpc, x, xd, ud = quad
    r1 = mpc.step(list(x), xd.tolist(), ud.tolist())
    np.testing.assert_array_equal(SO3.exp([0, 0, 1]), SO3.exp(np.array([0, 0, 1], dtype=np.int32)))
    assert r1.ok


def test_wrong_shapes(quad):
    q, mpc, x, xd, ud = quad
    with pytest.raises(ValueError, match=r"^x: expected shape \(10,\), got \(9,\)$"):
        mpc.step(x[:9], xd, ud)
    with pytest.raises(ValueError, match=r"^xd: expected shape \(>= 5, 10\), got \(4, 10\)$"):
        mpc.step(x, xd[:4], ud)
    with pytest.raises(ValueError, match=r"^ud: expected shape \(>= 4, 4\), got \(4, 3\)$"):
        mpc.step(x, xd, ud[:, :3])
    with pytest.raises(ValueError, match=r"xd: expected shape"):
        mpc.step(x, xd.ravel(), ud)
    with pytest.raises(ValueError, match=r"^w: expected shape \(3,\), got \(2, 3\)$"):
        SO3.exp(np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"quaternion \(w, x, y, z\) of shape \(4,\) or a rotation matrix"):
        SO3.log(np.zeros(5))
    with pytest.raises(ValueError, match=r"^delta: expected shape \(2,\)"):
        S2.boxplus([0, 0, 1.0], [0, 0, 0])
    with pytest.raises(ValueError, match=r"Q: expected a diagonal of shape \(9,\) or a matrix of shape \(9, 9\)"):
        QuadrotorMpc(q, Q=np.ones(4))
    with pytest.raises(ValueError, match="u_min"):
        QuadrotorMpc(q, u_min=np.zeros(3))
    with pytest.raises(ValueError, match="waypoints"):
        ommpc.reference.min_snap(np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"^xy: expected shape \(2,\)"):
        Surface("plane").point([1.0])
    with pytest.raises(ValueError):
        q.flow(x, np.zeros(5))


def test_wrong_dtypes(quad):
    q, mpc, x, xd, ud = quad
    with pytest.raises(TypeError, match=r"^x: expected a real \(float or integer\) array, got dtype complex128$"):
        mpc.step(x.astype(complex), xd, ud)
    with pytest.raises(TypeError, match=r"dtype bool"):
        SO3.exp(np.array([True, False, True]))
    with pytest.raises(TypeError, match=r"dtype <U1"):
        SO3.exp(["a", "b", "c"])
    with pytest.raises(TypeError, match="w: expected"):
        SO3.exp(None)
    with pytest.raises(TypeError, match="w: expected"):
        SO3.exp({"x": 1})
    with pytest.raises(TypeError):
        mpc.step(x, xd, object())


def test_non_contiguous_and_float32(quad):
    q, mpc, x, xd, ud = quad
    wide = np.zeros((5, 20))
    wide[:, ::2] = xd
    r1 = mpc.step(x, wide[:, ::2], ud.astype(np.float32))
    mpc.reset()
    r2 = mpc.step(x, xd, ud.astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(r1.u, r2.u)


def test_result_arrays_are_read_only_views(quad):
    q, mpc, x, xd, ud = quad
    r = mpc.step(x, xd, ud)
    assert r.predicted.shape == (5, 10) and r.plan.shape == (4, 4) and r.u.shape == (4,)
    assert r.predicted.dtype == np.float64
    with pytest.raises(ValueError):
        r.u[0] = 1.0
    # the same memory each access: no copy
    assert r.predicted.__array_interface__["data"][0] == r.predicted.__array_interface__["data"][0]


def test_ground_vehicle_shapes():
    g = GroundVehicle("hills")
    mpc = GroundVehicleMpc(g, horizon=3)
    x = g.state(0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"^x: expected shape \(3,\), got \(10,\)$"):
        mpc.step(np.zeros(10), np.tile(x, (4, 1)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"ud: expected shape \(>= 3, 2\)"):
        mpc.step(x, np.tile(x, (4, 1)), np.zeros((3, 4)))
