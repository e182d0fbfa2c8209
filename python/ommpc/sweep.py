"""Monte Carlo campaigns: trajectories x controllers x randomized plant parameters x seeds, run in
parallel on Dask distributed (docs/python.md, "Campaigns").

    python3 -m ommpc.sweep SPEC.yaml [--out DIR] [--workers N | --scheduler tcp://HOST:PORT]
                                     [--serial] [--no-resume]

A spec (YAML or JSON)::

    name: mass-and-latency
    seed: 7                      # master seed: run i's parameters and plant seed come from (seed, i)
    runs: 50                     # random draws; every draw flies every trajectory x controller
    trajectories: [helix-flips, accelerating-circle]
    controllers: [ommpc, geometric]   # ommpc.sim.controllers()
    plant: realistic
    config: {mpc: {horizon: 20}}      # the base configuration (sections plant, mpc, sim)
    parameters:                  # configuration keys drawn per run (dotted paths)
      plant.mass: {uniform: [0.9, 1.3]}
      plant.latency: {uniform: [0.0, 0.02]}
      plant.inertia: {scale: [0.8, 1.2], nominal: [0.010, 0.010, 0.018]}
      plant.motor.tau_up: {normal: [0.015, 0.002], min: 0.005}
      plant.noise.position: {choice: [0.0, 0.005, 0.02]}

Distributions: ``uniform: [lo, hi]``, ``normal: [mean, sd]`` (optional ``min``/``max`` clip),
``choice: [a, b, ...]``, ``scale: [lo, hi]`` with ``nominal`` (a uniform factor times the nominal
scalar or vector); ``size: k`` draws a vector of k independent values.

Each run is a function of its row alone (trajectory, controller, draw index, parameters, seed):
the same spec gives the same rows serially, on any number of workers, after a worker was killed
(Dask reruns its tasks elsewhere) and after a resume. Results go to DIR (default
``ommpc-sweep-<name>``): ``runs.jsonl`` (the partial results, one line per finished run: the
resume file), ``runs.csv`` and ``runs.json`` (every row, in run order), ``stats.csv`` /
``stats.md`` (mean, p95 and worst position error and failure rate per controller and
trajectory) and figures (``errors.png``: error distributions; ``failures.png``: failure rate
against each parameter). A run that raises records its error message (``error``) and counts as
failed; the campaign goes on.
"""

import argparse
import csv
import json
import math
import os
import sys
import time
from typing import Any, Callable, Dict, Iterable, List, Optional

import numpy as np

__all__ = ["load_spec", "expand", "run_row", "run", "statistics", "main"]

METRICS = [
    "pos_err_mean_m",
    "pos_err_rms_m",
    "pos_err_max_m",
    "att_err_mean_deg",
    "att_err_max_deg",
    "max_thrust_g",
    "max_rate_dps",
    "solver_failures",
    "diverged",
]


# ---------------------------------------------------------------------------------------------
# Spec and rows


def load_spec(spec) -> Dict[str, Any]:
    """A spec from a dict, a YAML / JSON file path, validated (ValueError naming the key)."""
    if isinstance(spec, (str, os.PathLike)):
        path = os.fspath(spec)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        try:
            import yaml  # Debian: python3-yaml

            spec = yaml.safe_load(text)
        except ImportError:
            spec = json.loads(text)
    if not isinstance(spec, dict):
        raise ValueError("spec: expected a mapping")
    known = {"name", "seed", "runs", "trajectories", "controllers", "plant", "config", "parameters"}
    unknown = set(spec) - known
    if unknown:
        raise ValueError(f"spec: unknown keys {sorted(unknown)} (known: {sorted(known)})")
    out = {
        "name": str(spec.get("name", "campaign")),
        "seed": int(spec.get("seed", 1)),
        "runs": int(spec.get("runs", 10)),
        "trajectories": _names(spec, "trajectories", "helix-flips"),
        "controllers": _names(spec, "controllers", "ommpc"),
        "plant": str(spec.get("plant", "realistic")),
        "config": dict(spec.get("config") or {}),
        "parameters": dict(spec.get("parameters") or {}),
    }
    if out["runs"] < 1:
        raise ValueError(f"spec: runs must be >= 1, got {out['runs']}")
    for key, dist in out["parameters"].items():
        _check_distribution(key, dist)
    return out


def _names(spec, key, default):
    """A list of names; one name alone is a list of one (not its characters)."""
    v = spec.get(key) or [default]
    if isinstance(v, (str, os.PathLike)):
        v = [v]
    if not isinstance(v, (list, tuple)):
        raise ValueError(f"spec: {key}: expected a name or a list of names, got {v!r:.60}")
    return [os.fspath(x) if isinstance(x, os.PathLike) else str(x) for x in v]


def _check_distribution(key, dist):
    if not isinstance(dist, dict):
        raise ValueError(f"parameters.{key}: expected a distribution mapping, got {dist!r}")
    kinds = [k for k in ("uniform", "normal", "choice", "scale") if k in dist]
    if len(kinds) != 1:
        raise ValueError(f"parameters.{key}: give one of uniform, normal, choice, scale")
    if kinds[0] == "scale" and "nominal" not in dist:
        raise ValueError(f"parameters.{key}: scale needs nominal")
    if kinds[0] in ("uniform", "normal", "scale") and len(dist[kinds[0]]) != 2:
        raise ValueError(f"parameters.{key}: {kinds[0]} takes two numbers")


def _draw(rng, dist):
    size = dist.get("size")
    if "uniform" in dist:
        lo, hi = dist["uniform"]
        v = rng.uniform(lo, hi, size)
    elif "normal" in dist:
        mean, sd = dist["normal"]
        v = rng.normal(mean, sd, size)
    elif "choice" in dist:
        opts = dist["choice"]
        v = opts[int(rng.integers(len(opts)))] if size is None else [
            opts[int(i)] for i in rng.integers(len(opts), size=size)
        ]
    else:
        lo, hi = dist["scale"]
        v = rng.uniform(lo, hi) * np.asarray(dist["nominal"], float)
    if "min" in dist or "max" in dist:
        v = np.clip(v, dist.get("min", -np.inf), dist.get("max", np.inf))
    if isinstance(v, np.ndarray):
        return [float(x) for x in v.ravel()] if v.ndim else float(v)
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    return v


def expand(spec) -> List[Dict[str, Any]]:
    """Every run of the spec, in order: draws x trajectories x controllers. Draw i's parameters
    and plant seed come from numpy's generator seeded with (seed, i): the same in any process."""
    spec = load_spec(spec)
    rows = []
    for i in range(spec["runs"]):
        rng = np.random.default_rng([spec["seed"], i])
        params = {k: _draw(rng, d) for k, d in sorted(spec["parameters"].items())}
        plant_seed = int(rng.integers(1, 2**31))
        for traj in spec["trajectories"]:
            for ctrl in spec["controllers"]:
                rows.append(
                    {
                        "run": len(rows),
                        "draw": i,
                        "trajectory": traj,
                        "controller": ctrl,
                        "plant": spec["plant"],
                        "seed": plant_seed,
                        "parameters": params,
                    }
                )
    return rows


def _nominal_model_drag(base, plant):
    """The rotor drag ``mpc.drag: auto`` gives the model for the base configuration: its plant's
    ``plant.drag.linear`` with d_x and d_y averaged on the realistic plant, none on the ideal."""
    if plant == "ideal":
        return [0.0, 0.0, 0.0]
    import yaml

    import ommpc

    d = yaml.safe_load(ommpc.sim.resolved_config(base))["plant"]["drag"]["linear"]
    dxy = 0.5 * (float(d[0]) + float(d[1]))
    return [dxy, dxy, float(d[2])]


def config_for(base, params, plant="realistic"):
    """The configuration of one run: the base with the draw's values set by dotted key. A draw of
    the plant's drag (``plant.drag.*``) under ``mpc.drag: auto`` (the default) would hand the drawn
    drag to the controllers' model as well, and the campaign would not test robustness to it:
    the model's drag is then pinned to the base configuration's nominal one."""
    cfg = json.loads(json.dumps(base))  # a deep copy of plain data
    mpc = cfg.get("mpc") or {}
    drag_auto = mpc.get("drag", "auto") == "auto" and "mpc.drag" not in params
    if drag_auto and any(k.startswith("plant.drag") for k in params):
        cfg.setdefault("mpc", {})
        if cfg["mpc"] is None:
            cfg["mpc"] = {}
        cfg["mpc"]["drag"] = _nominal_model_drag(base, plant)
    for key, value in params.items():
        node = cfg
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value
    return cfg


def run_row(row: Dict[str, Any], base_config: Dict[str, Any]) -> Dict[str, Any]:
    """Fly one run; the result row is the run's parameters and its summary metrics, or its error
    message. A function of its arguments alone (what makes retries and resumes exact)."""
    import ommpc

    out = {k: row[k] for k in ("run", "draw", "trajectory", "controller", "plant", "seed")}
    for k, v in row["parameters"].items():
        out[f"param.{k}"] = v
    t0 = time.perf_counter()
    try:
        cfg = config_for(base_config, row["parameters"], row["plant"])
        r = ommpc.sim.compare(
            [row["trajectory"]], [row["controller"]], plant=row["plant"], seed=row["seed"], config=cfg
        )[0]
        for m in METRICS:
            out[m] = r.get(m)
        out["failed"] = bool(r.get("failed", r.get("diverged") or r.get("solver_failures", 0) > 0))
        out["error"] = ""
    except Exception as e:  # a run that raises is a row with its message, not a stopped campaign
        for m in METRICS:
            out[m] = None
        out["failed"] = True
        out["error"] = f"{type(e).__name__}: {e}"
    out["wall_s"] = time.perf_counter() - t0
    return out


# ---------------------------------------------------------------------------------------------
# Running


def _write_atomic(path, text):
    """``text`` to ``path`` through a temporary file: complete or absent."""
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


_IDENTITY = ("run", "draw", "trajectory", "controller", "plant", "seed")


def _matches(result, row):
    """Whether ``result`` (a line of runs.jsonl) is the complete result of ``row``."""
    if not isinstance(result, dict):
        return False
    if any(result.get(k) != row[k] for k in _IDENTITY):
        return False
    if any(result.get(f"param.{k}") != v for k, v in row["parameters"].items()):
        return False
    return all(k in result for k in METRICS) and "failed" in result and "error" in result


def _read_partial(path, rows):
    """The finished runs of ``path`` that are results of ``rows`` (anything else — a line cut by
    a kill, a foreign or malformed line — is dropped and its run done again)."""
    done = {}
    if not os.path.exists(path):
        return done
    by_run = {r["run"]: r for r in rows}
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            line = line.strip()
            if not line:
                continue
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue
            run_id = r.get("run") if isinstance(r, dict) else None
            if isinstance(run_id, int) and run_id in by_run and _matches(r, by_run[run_id]):
                done[run_id] = r
    return done


def _spec_text(spec):
    return json.dumps(spec, sort_keys=True, indent=1)


def run(
    spec,
    out: Optional[str] = None,
    *,
    workers: Optional[int] = None,
    scheduler: Optional[str] = None,
    serial: bool = False,
    resume: bool = True,
    progress: Optional[bool] = None,
    on_result: Optional[Callable[[Dict[str, Any]], None]] = None,
    figures: bool = True,
) -> Dict[str, Any]:
    """Run a campaign; returns {"rows", "stats", "executed", "out", "elapsed_s", "runs_per_s"}.

    serial: in this process, one run after the other. Otherwise on Dask distributed: the
    cluster at ``scheduler`` (tcp://HOST:PORT), or a local cluster of ``workers`` processes
    (default: the machine's cores), one thread each. ``resume``: runs already in
    ``out/runs.jsonl`` are not run again. ``on_result(row)`` is called as each run finishes.
    """
    spec = load_spec(spec)
    rows = expand(spec)
    out = out or f"ommpc-sweep-{spec['name']}"
    os.makedirs(out, exist_ok=True)
    partial = os.path.join(out, "runs.jsonl")
    spec_path = os.path.join(out, "spec.json")
    if resume and os.path.exists(partial):
        try:
            with open(spec_path, encoding="utf-8") as f:
                same = json.dumps(json.load(f), sort_keys=True) == json.dumps(spec, sort_keys=True)
        except (OSError, ValueError):
            same = False
        if not same:
            raise ValueError(
                f"{partial}: written by another campaign spec (or without {spec_path}); "
                "resume=False (--no-resume) starts over, or give another output directory"
            )
    done = _read_partial(partial, rows) if resume else {}
    # the spec first (a resume checks it), then the finished runs alone, whole lines: a line
    # cut by a kill is not glued to the next result
    _write_atomic(spec_path, _spec_text(spec))
    _write_atomic(partial, "".join(json.dumps(done[k]) + "\n" for k in sorted(done)))
    todo = [r for r in rows if r["run"] not in done]
    bar = _progress(len(rows), len(rows) - len(todo), progress)
    t0 = time.perf_counter()
    with open(partial, "a", encoding="utf-8") as f:

        def record(result):
            done[result["run"]] = result
            f.write(json.dumps(result) + "\n")
            f.flush()
            if bar is not None:
                bar.update(1)
            if on_result is not None:
                on_result(result)

        if serial or not todo:
            for r in todo:
                record(run_row(r, spec["config"]))
        else:
            _run_dask(todo, spec["config"], record, workers, scheduler)
    elapsed = time.perf_counter() - t0
    if bar is not None:
        bar.close()
    results = [done[r["run"]] for r in rows]
    stats = statistics(results)
    _write_outputs(out, results, stats, spec, figures)
    return {
        "rows": results,
        "stats": stats,
        "executed": len(todo),
        "out": out,
        "elapsed_s": elapsed,
        "runs_per_s": len(todo) / elapsed if elapsed > 0 and todo else float("nan"),
    }


def _run_dask(todo, base, record, workers, scheduler):
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        n = workers or os.cpu_count() or 1
        cluster = LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0"
        )
        client = Client(cluster)
    try:
        # each task is one run; a task whose worker dies is rerun on another (Dask's
        # allowed-failures), an exception inside a run is caught by run_row itself
        futures = client.map(run_row, todo, base_config=base, pure=False, retries=2)
        for fut in as_completed(futures):
            record(fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _progress(total, initial, enabled):
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return None
    try:
        from tqdm import tqdm  # Debian: python3-tqdm
    except ImportError:
        return None
    return tqdm(total=total, initial=initial, unit="run", desc="sweep")


# ---------------------------------------------------------------------------------------------
# Results


def statistics(rows: Iterable[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """Per controller and trajectory: runs, failure rate, mean / p95 / worst of the mean
    position error over the runs that did not fail, and the worst attitude error."""
    groups: Dict[tuple, List[Dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["controller"], r["trajectory"]), []).append(r)
    out = []
    for (ctrl, traj), rs in sorted(groups.items()):
        ok = [r for r in rs if not r["failed"]]
        e = np.array([r["pos_err_mean_m"] for r in ok], float)
        emax = np.array([r["pos_err_max_m"] for r in ok], float)
        att = np.array([r["att_err_max_deg"] for r in ok], float)
        out.append(
            {
                "controller": ctrl,
                "trajectory": traj,
                "runs": len(rs),
                "failure_rate": 1.0 - len(ok) / len(rs),
                "errors": sum(1 for r in rs if r["error"]),
                "pos_err_mean_m": float(e.mean()) if len(e) else math.nan,
                "pos_err_mean_p95_m": float(np.percentile(e, 95)) if len(e) else math.nan,
                "pos_err_mean_worst_m": float(e.max()) if len(e) else math.nan,
                "pos_err_max_worst_m": float(emax.max()) if len(emax) else math.nan,
                "att_err_max_worst_deg": float(att.max()) if len(att) else math.nan,
            }
        )
    return out


def _columns(rows):
    cols = []
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    return cols


def _write_outputs(out, rows, stats, spec, figures):
    cols = _columns(rows)
    with open(os.path.join(out, "runs.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({k: json.dumps(v) if isinstance(v, list) else v for k, v in r.items()})
    with open(os.path.join(out, "runs.json"), "w", encoding="utf-8") as f:
        json.dump(rows, f, indent=1)
    with open(os.path.join(out, "stats.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(stats[0]) if stats else ["controller"])
        w.writeheader()
        w.writerows(stats)
    with open(os.path.join(out, "stats.md"), "w", encoding="utf-8") as f:
        f.write(stats_markdown(stats, spec))
    _write_atomic(os.path.join(out, "spec.json"), _spec_text(spec))
    if figures:
        _figures(out, rows, spec)


def stats_markdown(stats, spec=None) -> str:
    head = ""
    if spec is not None:
        head = (f"Campaign `{spec['name']}`: {spec['runs']} draws x {len(spec['trajectories'])} "
                f"trajectories x {len(spec['controllers'])} controllers, plant {spec['plant']}, "
                f"seed {spec['seed']}; randomized: {', '.join(spec['parameters']) or 'none'}.\n\n")
    lines = [
        "| controller | trajectory | runs | failure rate | mean pos. error, cm | p95, cm | worst, cm "
        "| worst max error, cm |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for s in stats:
        lines.append(
            f"| {s['controller']} | {s['trajectory']} | {s['runs']} | {100 * s['failure_rate']:.1f} % "
            f"| {100 * s['pos_err_mean_m']:.2f} | {100 * s['pos_err_mean_p95_m']:.2f} "
            f"| {100 * s['pos_err_mean_worst_m']:.2f} | {100 * s['pos_err_max_worst_m']:.2f} |"
        )
    return head + "\n".join(lines) + "\n"


def _figures(out, rows, spec):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    groups: Dict[str, List[float]] = {}
    for r in rows:
        if not r["failed"]:
            groups.setdefault(f"{r['controller']} / {r['trajectory']}", []).append(
                100 * r["pos_err_mean_m"]
            )
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for label, e in sorted(groups.items()):
        ax.hist(e, bins=20, histtype="step", label=label)
    ax.set_xlabel("mean position error of a run, cm")
    ax.set_ylabel("runs")
    ax.legend(fontsize=8)
    ax.set_title(f"{spec['name']}: error distributions (runs that did not fail)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "errors.png"), dpi=100)
    plt.close(fig)
    scalar = [k for k in spec["parameters"] if all(
        isinstance(r.get(f"param.{k}"), (int, float)) for r in rows)]
    if not scalar:
        return
    fig, axes = plt.subplots(1, len(scalar), figsize=(4 * len(scalar), 3.5), squeeze=False)
    for ax, k in zip(axes[0], scalar):
        for ctrl in spec["controllers"]:
            rs = [r for r in rows if r["controller"] == ctrl]
            v = np.array([r[f"param.{k}"] for r in rs], float)
            f_ = np.array([r["failed"] for r in rs], float)
            edges = np.unique(np.quantile(v, np.linspace(0, 1, 6)))
            if len(edges) < 2:
                continue
            idx = np.clip(np.searchsorted(edges, v, side="right") - 1, 0, len(edges) - 2)
            rate = [f_[idx == b].mean() if (idx == b).any() else np.nan for b in range(len(edges) - 1)]
            ax.plot(0.5 * (edges[1:] + edges[:-1]), 100 * np.array(rate), "o-", label=ctrl)
        ax.set_xlabel(k)
        ax.set_ylabel("failure rate, %")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "failures.png"), dpi=100)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# Command line


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="python3 -m ommpc.sweep",
        description="Run a Monte Carlo campaign of ommpc simulations on Dask distributed.",
    )
    ap.add_argument("spec", help="the campaign spec (YAML or JSON)")
    ap.add_argument("--out", help="results directory (default: ommpc-sweep-<name>)")
    ap.add_argument("--workers", type=int, help="local cluster size (default: the cores)")
    ap.add_argument("--scheduler", help="an existing Dask scheduler, tcp://HOST:PORT")
    ap.add_argument("--serial", action="store_true", help="no Dask: one run after the other")
    ap.add_argument("--no-resume", action="store_true", help="redo the runs of runs.jsonl")
    ap.add_argument("--no-figures", action="store_true")
    args = ap.parse_args(argv)
    res = run(
        args.spec,
        args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        serial=args.serial,
        resume=not args.no_resume,
        figures=not args.no_figures,
    )
    print(stats_markdown(res["stats"], load_spec(args.spec)))
    print(f"{res['executed']} runs executed ({len(res['rows']) - res['executed']} resumed) in "
          f"{res['elapsed_s']:.1f} s ({res['runs_per_s']:.2f} runs/s); results in {res['out']}/")
    return 0


if __name__ == "__main__":
    # run through the package module, so that Dask's workers unpickle ommpc.sweep.run_row
    from ommpc import sweep as _sweep

    sys.exit(_sweep.main())
