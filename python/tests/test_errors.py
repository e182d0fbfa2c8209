"""The exceptions mirror ommpc::Error and carry the C++ messages."""

import numpy as np
import pytest

import ommpc
from ommpc.manifold import S2, SO2, SO3, Surface


def test_hierarchy():
    assert issubclass(ommpc.Error, RuntimeError)
    for name in ["NonFiniteError", "NotOnManifoldError", "DomainError", "ConfigError", "IoError"]:
        cls = getattr(ommpc, name)
        assert issubclass(cls, ommpc.Error), name
        assert cls.__module__ == "ommpc"
        assert cls.__doc__


def test_not_orthonormal_rotation():
    R = np.eye(3)
    R[0, 1] = 0.1
    with pytest.raises(ommpc.NotOnManifoldError) as e:
        SO3.from_matrix(R)
    # the C++ message (src/manifold/so3.cpp, Rotation::fromMatrix)
    assert str(e.value).startswith("Rotation::fromMatrix: matrix is not orthonormal (max |RᵀR − I| = ")


def test_reflection():
    with pytest.raises(ommpc.NotOnManifoldError, match=r"det R = -1\.0+ \(a reflection"):
        SO3.log(np.diag([1.0, 1.0, -1.0]))


def test_non_unit_quaternion():
    with pytest.raises(ommpc.NotOnManifoldError, match="quaternion norm is 2.000000, not 1"):
        SO3.boxplus([2.0, 0, 0, 0], [0, 0, 0])


def test_non_finite():
    with pytest.raises(ommpc.NonFiniteError, match=r"^Rotation::exp: rotation vector is not finite or too large"):
        SO3.exp([np.nan, 0, 0])
    with pytest.raises(ommpc.NonFiniteError, match="SO3::boxplus: delta"):
        SO3.boxplus([1.0, 0, 0, 0], [np.inf, 0, 0])
    with pytest.raises(ommpc.NonFiniteError, match="Angle::fromRadians: angle is not finite"):
        SO2.wrap(float("nan"))


def test_non_unit_s2():
    with pytest.raises(ommpc.NotOnManifoldError, match="UnitVector3::fromVector: norm is 2.000000"):
        S2.boxplus([0, 0, 2.0], [0, 0])
    with pytest.raises(ommpc.NotOnManifoldError, match="the zero vector is not on S"):
        S2.oplus([0, 0, 0], [0, 0, 0])


def test_surface_errors():
    s = Surface("hills")
    p = s.point([1.0, 2.0])
    bad = p + np.array([0, 0, 0.5])
    with pytest.raises(ommpc.NotOnManifoldError, match=r"Surface point: z = .* but F\(x, y\) = "):
        s.validate(bad)
    with pytest.raises(ommpc.DomainError):
        s.point([1e3, 0.0])
    with pytest.raises(ommpc.ConfigError):
        Surface("no-such-surface")


def test_mpc_settings_errors():
    q = ommpc.models.Quadrotor()
    with pytest.raises(ommpc.ConfigError, match=r"^MPC settings: horizon N must be >= 1, got 0$"):
        ommpc.models.QuadrotorMpc(q, horizon=0)
    with pytest.raises(ommpc.ConfigError, match=r"^weight Q is not positive definite$"):
        ommpc.models.QuadrotorMpc(q, Q=-np.ones(9))
    with pytest.raises(ommpc.ConfigError, match="discretization must be one of euler, midpoint"):
        ommpc.models.QuadrotorMpc(q, discretization="rk4")
    with pytest.raises(ommpc.ConfigError, match=r"^MPC settings: u_min > u_max for input 0$"):
        ommpc.models.QuadrotorMpc(q, u_min=[2, -1, -1, -1], u_max=[1, 1, 1, 1])
    with pytest.raises(ommpc.ConfigError):
        ommpc.models.Quadrotor(gravity=-1.0)


def test_mpc_step_errors():
    q = ommpc.models.Quadrotor()
    mpc = ommpc.models.QuadrotorMpc(q, horizon=4)
    x = q.state()
    xd = np.tile(x, (5, 1))
    ud = np.tile(q.hover_input(), (4, 1))
    bad = x.copy()
    bad[6] = 3.0
    with pytest.raises(ommpc.NotOnManifoldError, match="^x: Rotation::fromQuaternion: quaternion norm is"):
        mpc.step(bad, xd, ud)
    xd_bad = xd.copy()
    xd_bad[2, 0] = np.nan
    with pytest.raises(ommpc.NonFiniteError):
        mpc.step(x, xd_bad, ud)
    ud_bad = ud.copy()
    ud_bad[1, 1] = np.inf
    with pytest.raises(ommpc.NonFiniteError, match="OnManifoldMpc::step: reference input contains a non-finite value"):
        mpc.step(x, xd, ud_bad)
    # the controller is still usable after the errors
    assert mpc.step(x, xd, ud).ok


def test_reference_errors(tmp_path):
    with pytest.raises(ommpc.ConfigError, match="no-such-trajectory"):
        ommpc.reference.trajectory("no-such-trajectory")
    f = tmp_path / "bad.csv"
    f.write_text("t,p.x,p.y,p.z\n0,0,0,1\nfoo,1,1,1\n")
    with pytest.raises(ommpc.ConfigError, match="bad.csv"):
        ommpc.reference.read_trajectory_file(str(f))
    # a missing input file is a configuration error in C++ (IoError is for writing)
    with pytest.raises(ommpc.ConfigError, match="missing.csv: cannot open file"):
        ommpc.reference.read_trajectory_file(str(tmp_path / "missing.csv"))
    with pytest.raises(ommpc.ConfigError, match="x.csv: cannot open for writing"):
        ommpc.reference.trajectory("helix-flips").write(str(tmp_path / "no" / "dir" / "x.csv"))
    with pytest.raises(ommpc.ConfigError):
        ommpc.reference.min_snap([[0, 0, 1], [0, 0, 1]])


def test_config_error_names_the_key():
    with pytest.raises(ommpc.ConfigError, match="horizon") as e:
        ommpc.sim.quadrotor("hover", config={"mpc": {"horizon": 0}}, log=False)
    assert "<config>" in str(e.value)
    with pytest.raises(ommpc.ConfigError, match="no_such_key"):
        ommpc.sim.quadrotor("hover", config={"mpc": {"no_such_key": 1}}, log=False)
    with pytest.raises(ommpc.ConfigError, match="plant"):
        ommpc.sim.quadrotor("hover", plant="wobbly", log=False)


def test_config_error_same_message_as_cli(cli, tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("mpc:\n  horizon: 20\n  rate: -5\n")
    r = cli("sim", "quadrotor", "-t", "hover", "--config", str(f), check=False)
    assert r.returncode != 0
    with pytest.raises(ommpc.ConfigError) as e:
        ommpc.sim.quadrotor("hover", config=str(f), log=False)
    assert str(e.value) in r.stderr, (str(e.value), r.stderr)


def test_model_errors():
    q = ommpc.models.Quadrotor()
    x = q.state()
    with pytest.raises(ommpc.NonFiniteError, match="^Quadrotor.step: u contains a non-finite value"):
        q.step(x, [np.nan, 0, 0, 0], 0.01)
    with pytest.raises(ommpc.NotOnManifoldError, match="Rotation::fromMatrix: matrix is not orthonormal"):
        q.state(attitude=2 * np.eye(3))
    with pytest.raises(ommpc.ConfigError, match="frame must be 'enu-flu' or 'ned-frd'"):
        ommpc.models.Quadrotor(frame="nwu")
    g = ommpc.models.GroundVehicle("hills")
    with pytest.raises(ommpc.DomainError, match="^state: Surface::point"):
        g.state(1e3, 0.0, 0.0)
    with pytest.raises(ommpc.NonFiniteError, match="Angle::fromRadians"):
        g.state(0.0, 0.0, np.inf)


def test_bad_seeds_are_config_errors():
    for bad in (-1, 2**64, "3", 3.5, True):
        with pytest.raises(ommpc.ConfigError, match=r"seed: expected a seed in \[0, 18446744073709551615\]"):
            ommpc.sim.quadrotor("hover", plant="ideal", seed=bad)
    r = ommpc.sim.quadrotor("hover", plant="ideal", seed=2**64 - 1, log=False)  # the largest
    assert r.summary["pos_err_mean_m"] >= 0.0


def test_reference_window_bounds():
    quad = ommpc.models.Quadrotor()
    ref = ommpc.reference.QuadrotorReference(ommpc.reference.trajectory("hover"), quad)
    with pytest.raises(ommpc.ConfigError, match="window: N must be in"):
        ref.window(0.0, 2**31 - 1, 0.01)
    with pytest.raises(ommpc.NonFiniteError, match="t0"):
        ref.window(float("nan"), 8, 0.01)


def test_an_alias_inside_its_own_anchor_is_a_config_error(tmp_path):
    cfg = tmp_path / "cycle.yaml"
    cfg.write_text("a: &x [*x]\n")
    with pytest.raises(ommpc.ConfigError, match="nests deeper than 64 levels"):
        ommpc.sim.quadrotor("hover", plant="ideal", config=str(cfg))


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_times_and_arc_lengths(bad):
    # the C++ references clamp time to [0, duration]; a NaN must not quietly become the start
    from ommpc import models, reference
    traj = reference.trajectory("helix-flips")
    ref = reference.QuadrotorReference(traj)
    path = reference.path("figure-eight")
    ugv = reference.GroundVehicleReference(path, models.GroundVehicle("plane"), 1.0)
    cases = [
        (lambda: traj.evaluate(bad), r"Trajectory\.evaluate: t is not finite"),
        (lambda: traj.sample([0.0, 1.0, bad]), r"t\[2\] is not finite"),
        (lambda: ref.sample(bad), r"QuadrotorReference\.sample: t is not finite"),
        (lambda: ref.sample_many(np.array([bad])), r"t\[0\] is not finite"),
        (lambda: path.evaluate(bad), r"Path2d\.evaluate: s is not finite"),
        (lambda: ugv.sample(bad), r"GroundVehicleReference\.sample: t is not finite"),
    ]
    for call, message in cases:
        with pytest.raises(ommpc.NonFiniteError, match=message):
            call()
    assert np.allclose(traj.evaluate(1.0)["p"], traj.sample([1.0])["p"][0])  # finite still works
