"""The manifolds against independent NumPy formulas and their own axioms."""

import numpy as np
import pytest

from ommpc.manifold import S2, SO2, SO3, Surface

rng = np.random.default_rng(3)


def rodrigues(w):
    th = np.linalg.norm(w)
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    if th < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + np.sin(th) / th * K + (1 - np.cos(th)) / th**2 * K @ K


def quat_matrix(q):
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_rotvec(scale=2.5):
    return rng.normal(size=3) * scale / np.sqrt(3)


def test_exp_is_rodrigues_and_scalar_first():
    w = np.array([0.0, 0.0, np.pi / 2])
    q = SO3.exp(w)
    np.testing.assert_allclose(q, [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)], atol=1e-15)
    for _ in range(20):
        w = random_rotvec()
        q = SO3.exp(w)
        assert abs(np.linalg.norm(q) - 1) < 1e-15
        np.testing.assert_allclose(quat_matrix(q), rodrigues(w), atol=1e-13)
        np.testing.assert_allclose(SO3.matrix(q), rodrigues(w), atol=1e-13)
        np.testing.assert_allclose(SO3.exp_matrix(w), rodrigues(w), atol=1e-13)


def test_log_inverts_exp():
    for _ in range(20):
        w = random_rotvec()
        if np.linalg.norm(w) >= np.pi:
            continue
        np.testing.assert_allclose(SO3.log(SO3.exp(w)), w, atol=1e-12)
        np.testing.assert_allclose(SO3.log(SO3.exp_matrix(w)), w, atol=1e-12)


def test_boxplus_boxminus_right_perturbation():
    for _ in range(20):
        x = SO3.exp(random_rotvec())
        d = random_rotvec(1.0)
        y = SO3.boxplus(x, d)
        np.testing.assert_allclose(SO3.matrix(y), SO3.matrix(x) @ rodrigues(d), atol=1e-13)
        np.testing.assert_allclose(SO3.boxminus(y, x), d, atol=1e-12)
        np.testing.assert_allclose(SO3.matrix(SO3.oplus(x, d)), SO3.matrix(y), atol=1e-13)
        # a matrix is accepted wherever a rotation is
        np.testing.assert_allclose(SO3.boxminus(SO3.matrix(y), SO3.matrix(x)), d, atol=1e-12)


def test_jacobians():
    for _ in range(10):
        v = random_rotvec(1.0)
        x = SO3.exp(random_rotvec())
        np.testing.assert_allclose(SO3.Gx(x, v), rodrigues(-v), atol=1e-13)
        Jr = SO3.right_jacobian(v)
        np.testing.assert_allclose(SO3.Gf(x, v), Jr, atol=1e-15)
        np.testing.assert_allclose(SO3.right_jacobian_inverse(v) @ Jr, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(SO3.left_jacobian(v), Jr.T, atol=1e-15)
        # Exp(v + e) ~ Exp(v) Exp(J_r e), numerically
        e = 1e-6 * rng.normal(size=3)
        lhs = SO3.exp_matrix(v + e)
        rhs = SO3.exp_matrix(v) @ SO3.exp_matrix(Jr @ e)
        assert np.abs(lhs - rhs).max() < 1e-10


def test_hat_vee():
    w = rng.normal(size=3)
    a = rng.normal(size=3)
    np.testing.assert_allclose(SO3.hat(w) @ a, np.cross(w, a), atol=1e-15)
    np.testing.assert_array_equal(SO3.vee(SO3.hat(w)), w)


def test_from_matrix_round_trip():
    for _ in range(10):
        q = SO3.exp(random_rotvec())
        q2 = SO3.from_matrix(SO3.matrix(q))
        # the same rotation: q or -q
        assert min(np.abs(q - q2).max(), np.abs(q + q2).max()) < 1e-14


def test_s2():
    for _ in range(10):
        x = rng.normal(size=3)
        x /= np.linalg.norm(x)
        B = S2.tangent_basis(x)
        np.testing.assert_allclose(B.T @ B, np.eye(2), atol=1e-14)
        np.testing.assert_allclose(B.T @ x, np.zeros(2), atol=1e-14)
        d = rng.normal(size=2)
        y = S2.boxplus(x, d)
        assert abs(np.linalg.norm(y) - 1) < 1e-14
        np.testing.assert_allclose(y, rodrigues(B @ d) @ x, atol=1e-13)
        np.testing.assert_allclose(S2.boxminus(y, x), d, atol=1e-10)
        v = rng.normal(size=3)
        np.testing.assert_allclose(S2.oplus(x, v), rodrigues(v) @ x, atol=1e-13)
        assert S2.Gx(x, v).shape == (2, 2) and S2.Gf(x, v).shape == (2, 3)


def test_so2():
    assert SO2.wrap(3 * np.pi) == pytest.approx(np.pi)
    assert SO2.wrap(-np.pi) == pytest.approx(np.pi)
    assert SO2.boxminus(0.1, 2 * np.pi - 0.1) == pytest.approx(0.2)
    assert SO2.boxplus(3.0, 0.5) == pytest.approx(3.5 - 2 * np.pi)
    np.testing.assert_allclose(SO2.matrix(0.3), rodrigues([0, 0, 0.3])[:2, :2], atol=1e-15)


def test_surface():
    s = Surface("hills")
    assert s.name
    lo, hi = s.domain
    assert (lo < hi).all()
    p = s.point([1.0, -2.0])
    assert p[2] == s.height([1.0, -2.0])
    h, g, H = s.local([1.0, -2.0])
    eps = 1e-6
    gx = (s.height([1 + eps, -2.0]) - s.height([1 - eps, -2.0])) / (2 * eps)
    assert g[0] == pytest.approx(gx, abs=1e-7)
    np.testing.assert_allclose(H, H.T, atol=1e-12)
    q = s.boxplus(p, [0.5, 0.25])
    np.testing.assert_allclose(q[:2], [1.5, -1.75])
    assert q[2] == pytest.approx(s.height([1.5, -1.75]))
    np.testing.assert_allclose(s.boxminus(q, p), [0.5, 0.25])
    s.validate(q)
