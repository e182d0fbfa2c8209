"""ommpc.sweep: Dask campaigns give the serial rows, survive a killed worker, resume exactly."""

import json
import os
import shutil
import signal

import pytest

distributed = pytest.importorskip("distributed")

from ommpc import sweep  # noqa: E402

# tornado (under distributed) on Python 3.11
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

SPEC = {
    "name": "test",
    "seed": 11,
    "runs": 20,
    "trajectories": ["hover"],
    "controllers": ["ommpc", "geometric"],  # 20 draws x 2 = 40 runs
    "plant": "realistic",
    "config": {"mpc": {"horizon": 8, "rate": 100}, "sim": {"settle": 0.2}},
    "parameters": {
        "plant.mass": {"uniform": [0.9, 1.3]},
        "plant.latency": {"uniform": [0.0, 0.02]},
        "plant.inertia": {"scale": [0.8, 1.2], "nominal": [0.010, 0.010, 0.018]},
        "plant.noise.position": {"choice": [0.0, 0.005, 0.02]},
    },
}


def same(rows):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return sweep.run(SPEC, str(out), serial=True, figures=False, progress=False)


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as c:
        yield c


def test_rows_are_deterministic_and_complete(serial):
    rows = serial["rows"]
    assert len(rows) == 40 and [r["run"] for r in rows] == list(range(40))
    assert all(r["error"] == "" for r in rows)
    assert len({r["param.plant.mass"] for r in rows}) == 20  # one draw per two runs
    assert rows[0]["param.plant.mass"] == rows[1]["param.plant.mass"]
    again = sweep.expand(SPEC)
    assert [r["parameters"] for r in again] == [r["parameters"] for r in sweep.expand(SPEC)]
    stats = {(s["controller"], s["trajectory"]): s for s in serial["stats"]}
    assert stats[("ommpc", "hover")]["runs"] == 20
    for name in ["runs.csv", "runs.json", "runs.jsonl", "stats.csv", "stats.md"]:
        assert os.path.exists(os.path.join(serial["out"], name)), name


def test_dask_equals_serial(serial, cluster, tmp_path):
    res = sweep.run(SPEC, str(tmp_path), scheduler=cluster.scheduler_address, figures=False,
                    progress=False)
    assert res["executed"] == 40
    assert same(res["rows"]) == same(serial["rows"])


def test_killed_worker_still_completes(serial, tmp_path):
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as c, distributed.Client(c) as client:
        pids = list(client.run(os.getpid).values())
        state = {"n": 0}

        def kill_one(_row):
            state["n"] += 1
            if state["n"] == 5:
                os.kill(pids[0], signal.SIGKILL)

        res = sweep.run(SPEC, str(tmp_path), scheduler=c.scheduler_address, figures=False,
                        progress=False, on_result=kill_one)
    assert state["n"] == 40
    with pytest.raises(ProcessLookupError):  # the worker really died mid-campaign
        os.kill(pids[0], 0)
    assert same(res["rows"]) == same(serial["rows"])


def test_resume_runs_only_the_missing_rows(serial, tmp_path):
    with open(os.path.join(serial["out"], "runs.jsonl")) as f:
        lines = f.readlines()
    half = [ln for ln in lines if json.loads(ln)["run"] % 2 == 0]
    shutil.copy(os.path.join(serial["out"], "spec.json"), tmp_path / "spec.json")
    forged = dict(json.loads(half[0]), run=1, trajectory="EVIL")  # not run 1's result
    with open(tmp_path / "runs.jsonl", "w") as f:
        f.writelines(half)
        f.write('5\n[1, 2]\n{"x": 1}\n{"run": 5}\n' + json.dumps(forged) + "\n")
        f.write('{"run": 3, "cut by a ki')  # a line a killed campaign left half-written
    seen = []
    res = sweep.run(SPEC, str(tmp_path), serial=True, figures=False, progress=False,
                    on_result=lambda r: seen.append(r["run"]))
    assert res["executed"] == 20
    assert sorted(seen) == list(range(1, 40, 2))
    assert same(res["rows"]) == same(serial["rows"])
    # nothing left to do: the cut line was not glued to the next result
    again = sweep.run(SPEC, str(tmp_path), serial=True, figures=False, progress=False)
    assert again["executed"] == 0
    assert same(again["rows"]) == same(serial["rows"])


def test_resume_refuses_another_specs_results(serial, tmp_path):
    out = tmp_path / "other"
    shutil.copytree(serial["out"], out)
    with pytest.raises(ValueError, match="another campaign spec"):
        sweep.run(dict(SPEC, trajectories=["step"]), str(out), serial=True, figures=False,
                  progress=False)
    os.remove(out / "spec.json")  # results of unknown provenance
    with pytest.raises(ValueError, match="another campaign spec"):
        sweep.run(SPEC, str(out), serial=True, figures=False, progress=False)


def test_a_single_name_is_one_name():
    rows = sweep.expand(dict(runs=1, trajectories="hover", controllers="ommpc"))
    assert [(r["trajectory"], r["controller"]) for r in rows] == [("hover", "ommpc")]


def test_a_run_that_raises_is_recorded(tmp_path):
    spec = dict(SPEC, runs=2, controllers=["ommpc"],
                parameters={"plant.mass": {"choice": [1.0, 500.0]}})
    res = sweep.run(spec, str(tmp_path), serial=True, figures=False, progress=False)
    bad = [r for r in res["rows"] if r["error"]]
    good = [r for r in res["rows"] if not r["error"]]
    for r in bad:
        assert r["failed"] and r["error"].startswith("ConfigError: ") and "mass" in r["error"]
    assert all(r["param.plant.mass"] == 500.0 for r in bad)
    assert all(r["param.plant.mass"] == 1.0 for r in good)


def test_spec_errors():
    with pytest.raises(ValueError, match="unknown keys"):
        sweep.load_spec({"runz": 3})
    with pytest.raises(ValueError, match="parameters.plant.mass"):
        sweep.load_spec({"parameters": {"plant.mass": {"uniform": [1]}}})


def test_a_drawn_plant_drag_keeps_the_nominal_model_drag():
    """With mpc.drag: auto the model follows the plant's drag; a draw of the plant's drag must not
    reach the model, or the campaign would not test robustness to it."""
    import ommpc

    config_for = sweep.config_for
    drawn = {"plant.drag.linear": [0.6, 0.6, 0.2]}
    cfg = config_for({}, drawn)
    assert cfg["mpc"]["drag"] == pytest.approx([0.4, 0.4, 0.1])  # the default plant's
    assert cfg["plant"]["drag"]["linear"] == [0.6, 0.6, 0.2]
    assert config_for({}, drawn, "ideal")["mpc"]["drag"] == [0.0, 0.0, 0.0]
    # the base's own plant drag is the nominal one (d_x, d_y averaged)
    base = {"plant": {"drag": {"linear": [0.5, 0.3, 0.2]}}}
    assert config_for(base, drawn)["mpc"]["drag"] == pytest.approx([0.4, 0.4, 0.2])
    # an explicit model drag, or a draw of it, is left alone; other draws change nothing
    explicit = {"mpc": {"drag": [0.3, 0.3, 0.1]}}
    assert config_for(explicit, drawn)["mpc"]["drag"] == [0.3, 0.3, 0.1]
    both = dict(drawn, **{"mpc.drag": [0.2, 0.2, 0.0]})
    assert config_for({}, both)["mpc"]["drag"] == [0.2, 0.2, 0.0]
    assert "mpc" not in config_for({}, {"plant.mass": 1.2})
    # the resolved configuration of the pinned run keeps the nominal model drag
    import yaml

    resolved = yaml.safe_load(ommpc.sim.resolved_config(cfg))
    assert resolved["mpc"]["drag"] == pytest.approx([0.4, 0.4, 0.1])
    assert resolved["plant"]["drag"]["linear"] == pytest.approx([0.6, 0.6, 0.2])
