"""ommpc.sim: the summaries equal the command line's --json; the GIL is released."""

import json

import numpy as np
import pytest

import ommpc
from gil import longest_main_thread_stall, machine_is_idle, parallel_speedup

# wall-clock and per-step timing differ from run to run; everything else is deterministic
TIMING_KEYS = {"wall_time_s", "step_us_median", "step_us_p99", "step_us_max"}
# a short, cheap configuration (the defaults fly at 400 Hz with N = 20)
FAST = {"mpc": {"horizon": 8, "rate": 100}, "sim": {"settle": 0.2}}


def strip(summary):
    return {k: v for k, v in summary.items() if k not in TIMING_KEYS}


@pytest.mark.parametrize("plant,seed", [("realistic", 3), ("ideal", 1)])
def test_quadrotor_summary_equals_cli(cli, tmp_path, plant, seed):
    cfg = tmp_path / "fast.yaml"
    cfg.write_text(json.dumps(FAST))
    r = cli("sim", "quadrotor", "-t", "hover", "--plant", plant, "--seed", str(seed), "--config", str(cfg), "--json")
    expected = json.loads(r.stdout)
    got = ommpc.sim.quadrotor("hover", plant=plant, seed=seed, config=FAST, log=False)
    assert got.log is None
    assert set(got.summary) == set(expected)
    assert strip(got.summary) == strip(expected)
    # a path to the same file gives the same
    got2 = ommpc.sim.quadrotor("hover", plant=plant, seed=seed, config=str(cfg), log=False)
    assert strip(got2.summary) == strip(expected)


def test_ugv_summary_equals_cli(cli):
    r = cli("sim", "ugv", "--surface", "plane", "--path", "s-curve", "--seed", "2", "--json")
    expected = json.loads(r.stdout)
    got = ommpc.sim.ugv("plane", "s-curve", seed=2, log=False)
    assert set(got.summary) == set(expected)
    assert strip(got.summary) == strip(expected)


def test_quadrotor_log_and_summary_agree():
    summary, log = ommpc.sim.quadrotor("hover", plant="realistic", seed=5, config=FAST)
    n = len(log["t"])
    assert n > 10
    for key, width in [("p", 3), ("p_ref", 3), ("v", 3), ("q", 4), ("q_ref", 4), ("u", 4), ("omega", 3)]:
        assert log[key].shape == (n, width), key
    for key in ["pos_err", "att_err_deg", "thrust_actual", "solve_us", "iterations", "status"]:
        assert log[key].shape == (n,), key
    np.testing.assert_allclose(np.linalg.norm(log["q"], axis=1), 1.0, atol=1e-9)
    np.testing.assert_allclose(log["pos_err"], np.linalg.norm(log["p"] - log["p_ref"], axis=1), atol=1e-12)
    assert summary["pos_err_max_m"] == pytest.approx(log["pos_err"].max(), rel=1e-12)
    assert summary["plant"] == "realistic" and summary["trajectory"] == "hover"


def test_seed_changes_the_realistic_run():
    a = ommpc.sim.quadrotor("hover", plant="realistic", seed=1, config=FAST, log=False).summary
    b = ommpc.sim.quadrotor("hover", plant="realistic", seed=2, config=FAST, log=False).summary
    assert a["pos_err_mean_m"] != b["pos_err_mean_m"]


def test_trajectory_object_equals_name():
    traj = ommpc.reference.trajectory("hover")
    a = ommpc.sim.quadrotor(traj, seed=4, config=FAST, log=False).summary
    b = ommpc.sim.quadrotor("hover", seed=4, config=FAST, log=False).summary
    assert strip(a) == strip(b)


def test_min_snap_flies():
    wp = [[0, 0, 1], [2, 0, 1.5], [2, 2, 1], [0, 2, 1.2]]
    traj = ommpc.reference.min_snap(wp, max_speed=2.0)
    s = ommpc.sim.quadrotor(traj, plant="ideal", config=FAST, log=False).summary
    assert not s["diverged"] and s["pos_err_max_m"] < 0.1


def test_compare_rows():
    rows = ommpc.sim.compare(["hover"], ["ommpc", "geometric"], plant="ideal", config=FAST)
    assert [r["controller"] for r in rows] == ["ommpc", "geometric"]
    assert all(r["trajectory"] == "hover" for r in rows)
    assert "failed" in rows[0]
    with pytest.raises(ommpc.ConfigError, match="no-such"):
        ommpc.sim.compare(["hover"], ["no-such"])


def test_resolved_config():
    text = ommpc.sim.resolved_config(FAST)
    assert "horizon: 8" in text
    assert "horizon" in ommpc.sim.resolved_config(None, kind="ugv")


def _simulation():
    cfg = {"mpc": {"horizon": 20, "rate": 200}, "sim": {"settle": 4.0}}
    ommpc.sim.quadrotor("hover", plant="ideal", config=cfg, log=False)


def test_gil_released_during_simulations():
    """While a thread simulates, the main thread keeps running Python."""
    gap, span = longest_main_thread_stall(_simulation)
    assert span > 0.05
    assert gap < 0.25 * span, (gap, span)


def test_two_simulations_in_threads_beat_serial():
    """Two simulations in two threads finish in less than the serial time (2 cores)."""
    if not machine_is_idle():
        pytest.skip("needs two idle cores")
    serial, parallel = parallel_speedup(_simulation)
    assert parallel < 0.8 * serial, (parallel, serial)


def test_compare_equals_cli(cli, tmp_path):
    cfg = tmp_path / "fast.yaml"
    cfg.write_text(json.dumps(FAST))
    r = cli("compare", "-t", "hover", "--controllers", "ommpc", "geometric", "--plant", "realistic",
            "--seed", "3", "--config", str(cfg), "--json", "--no-figures", "-q",
            "--out", str(tmp_path / "report"))
    expected = json.loads(r.stdout)
    got = ommpc.compare(["hover"], ["ommpc", "geometric"], plant="realistic", seed=3, config=FAST)
    assert len(got) == len(expected) == 2
    for g, e in zip(got, expected):
        e.pop("log", None)
        assert set(g) == set(e)
        assert strip(g) == strip(e)


def test_dataframe_is_optional():
    res = ommpc.sim.quadrotor("hover", plant="ideal", config=FAST)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="needs pandas"):
            res.dataframe()
        return
    df = res.dataframe()
    assert len(df) == len(res.log["t"])
    assert {"t", "p.x", "p.z", "q.w", "u.0", "pos_err"} <= set(df.columns)
