"""The figure scripts of apps/plots (embedded into `ommpc` for --plot): the bounds they read from
the config.yaml beside a log, and the quadrotor figures drawn from a small synthetic log."""

import math
import os
import subprocess
import sys

import pytest

PLOTS = os.path.join(os.path.dirname(__file__), "..", "..", "apps", "plots")
pytest.importorskip("matplotlib")
pytest.importorskip("numpy")
sys.path.insert(0, os.path.abspath(PLOTS))
import plot_common  # noqa: E402

CONFIG = """# ommpc sim quadrotor: the resolved configuration of this run
sim:
  plant: realistic
mpc:
  horizon: 20
  thrust_min: 0.5
  thrust_max: 31.5
  rate_max: 9.0
  q: [1.0, 2.0]
plant:
  mass: 1.1
  motor:
    thrust_min: 0.3
    thrust_max: 12.1
"""

COLUMNS = ("t,p.x,p.y,p.z,p_ref.x,p_ref.y,p_ref.z,v.x,v.y,v.z,v_ref.x,v_ref.y,v_ref.z,R.qw,R.qx,"
           "R.qy,R.qz,R_ref.qw,R_ref.qx,R_ref.qy,R_ref.qz,omega.x,omega.y,omega.z,u.a_T,u.wx,u.wy,"
           "u.wz,u_ref.a_T,u_ref.wx,u_ref.wy,u_ref.wz,thrust_actual,pos_err,att_err_deg,solve_us,"
           "iterations,status").split(",")


def write_log(folder, n=50):
    with open(os.path.join(folder, "config.yaml"), "w") as f:
        f.write(CONFIG)
    path = os.path.join(folder, "circle.csv")
    with open(path, "w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for k in range(n):
            t = 0.01 * k
            row = dict.fromkeys(COLUMNS, 0.0)
            row.update({"t": t, "p.x": math.cos(t), "p.y": math.sin(t), "p.z": 1.0,
                        "p_ref.x": math.cos(t), "p_ref.y": math.sin(t), "p_ref.z": 1.0,
                        "v.x": -math.sin(t), "v.y": math.cos(t), "R.qw": 1.0, "R_ref.qw": 1.0,
                        "omega.z": 0.5, "u.a_T": 9.81, "u.wz": 0.5, "thrust_actual": 9.8,
                        "pos_err": 0.01, "att_err_deg": 1.0 + k, "solve_us": 80.0 + k,
                        "iterations": 1})
            f.write(",".join(repr(float(row[c])) for c in COLUMNS) + "\n")
    return path


def test_config_value_follows_the_sections(tmp_path):
    log = write_log(str(tmp_path))
    assert plot_common.config_value(log, "mpc.thrust_max") == 31.5
    assert plot_common.config_value(log, "plant.motor.thrust_max") == 12.1
    assert plot_common.config_value(log, "thrust_max") == 31.5  # the first at any depth
    assert plot_common.config_value(str(tmp_path), "mpc.rate_max") == 9.0  # a folder too
    assert plot_common.config_entry(log, "sim.plant") == "realistic"
    assert plot_common.config_value(log, "sim.plant") is None  # not a number
    assert plot_common.config_value(log, "mpc.q") is None
    assert plot_common.config_value(log, "plant.thrust_max") is None  # not in that section
    assert plot_common.config_value(os.path.join(str(tmp_path), "none", "x.csv"), "mpc.dt") is None
    assert plot_common.config_bounds(log, "mpc.rate_max", symmetric=True) == [
        (9.0, "mpc.rate_max 9"), (-9.0, "−9")]


def test_quadrotor_figures_read_the_bounds(tmp_path):
    log = write_log(str(tmp_path))
    import plot_quadrotor
    tmax, motors = plot_quadrotor.input_bounds(log)
    assert tmax == 31.5
    assert motors == pytest.approx(4 * 12.1 / 1.1)
    env = dict(os.environ, PYTHONPATH=os.path.abspath(PLOTS), MPLBACKEND="Agg")
    subprocess.run([sys.executable, os.path.join(PLOTS, "plot_quadrotor.py"), log], check=True,
                   env=env, timeout=120)
    for name in ("circle_tracking.png", "circle_timing.png"):
        with open(os.path.join(str(tmp_path), name), "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    os.remove(os.path.join(str(tmp_path), "config.yaml"))  # without it: no bounds, still a figure
    assert plot_quadrotor.input_bounds(log) == (None, None)
    subprocess.run([sys.executable, os.path.join(PLOTS, "plot_quadrotor.py"), log], check=True,
                   env=env, timeout=120)
