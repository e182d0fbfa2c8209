"""Closed-loop simulations: the command line's ``ommpc sim quadrotor``, ``ommpc sim ugv`` and
``ommpc compare``, run in-process (the GIL is released while they fly).

Configuration: ``config`` is a dict with the sections of the YAML configuration files
(``plant``, ``mpc``, ``sim``; docs/simulator.md, docs/ugv-simulator.md), or the path of such a
file. A dict is written as a JSON document -- JSON is YAML -- and read by the command line's own
reader: every key, range and error message is the CLI's (``ConfigError`` naming the key, the
document ``<config>`` and the line). ``plant`` and ``seed`` override the configuration as
``--plant`` and ``--seed`` do.

Results: a ``SimResult`` (a named tuple ``(summary, log)``): ``summary`` is the dict that
``ommpc sim ... --json`` prints, ``log`` a dict of NumPy arrays, one row per 10 ms
(``None`` with ``log=False``); ``SimResult.dataframe()`` gives the log as a pandas DataFrame
when pandas is installed.
"""

import json
import os
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _ommpc

_sim = _ommpc.sim

ConfigLike = Union[None, Dict[str, Any], str, "os.PathLike[str]"]

__all__ = [
    "SimResult",
    "quadrotor",
    "ugv",
    "pendulum",
    "slung_load",
    "compare",
    "controllers",
    "resolved_config",
]


class SimResult(NamedTuple):
    """A simulation's summary (dict, the CLI's ``--json``) and log (dict of arrays or None)."""

    summary: Dict[str, Any]
    log: Optional[Dict[str, np.ndarray]]

    def dataframe(self):
        """The log as a pandas DataFrame (vector columns split as ``p.x``, ``q.w``, ...).
        Raises ImportError when pandas is not installed."""
        return log_dataframe(self.log)


_COMPONENTS = {
    3: ("x", "y", "z"),
    4: ("0", "1", "2", "3"),
    2: ("0", "1"),
}
_NAMED = {
    "q": ("w", "x", "y", "z"),
    "q_ref": ("w", "x", "y", "z"),
    "u": None,
    "u_ref": None,
}


def log_dataframe(log: Optional[Dict[str, np.ndarray]]):
    """A log dict as a pandas DataFrame (pandas is optional: ImportError without it)."""
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - pandas is not installed on the CI machine
        raise ImportError("SimResult.dataframe() needs pandas (Debian: python3-pandas)") from e
    if log is None:
        raise ValueError("this result has no log (run with log=True)")
    columns = {}
    for name, values in log.items():
        if values.ndim == 1:
            columns[name] = values
            continue
        width = values.shape[1]
        parts = _NAMED.get(name) or _COMPONENTS.get(width) or tuple(str(i) for i in range(width))
        for i, part in enumerate(parts):
            columns[f"{name}.{part}"] = values[:, i]
    return pd.DataFrame(columns)


def _config_text(config: ConfigLike):
    """(YAML text, document name) for the C++ reader."""
    if config is None:
        return "", "<config>"
    if isinstance(config, dict):
        # indented: one key per line, so that the reader's line numbers point at the key
        return json.dumps(config, indent=1, allow_nan=True), "<config>"
    if isinstance(config, (str, os.PathLike)):
        path = os.fspath(config)
        try:
            with open(path, encoding="utf-8") as f:
                return f.read(), path
        except OSError as e:
            raise _ommpc.IoError(f"{path}: cannot read the configuration: {e.strerror}") from e
    raise TypeError(f"config: expected a dict or a file path, got {type(config).__name__}")


def _seed(seed) -> Optional[int]:
    """None, or a seed in [0, 2**64 - 1] (as ``--seed`` takes): else ommpc.ConfigError."""
    if seed is None:
        return None
    ok = isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_))
    if ok and 0 <= int(seed) <= 2**64 - 1:
        return int(seed)
    raise _ommpc.ConfigError(
        f"seed: expected a seed in [0, 18446744073709551615], got {seed!r:.60}"
    )


def _plant(plant: Optional[str]) -> str:
    if plant is None:
        return ""
    if not isinstance(plant, str):
        raise TypeError(f"plant: expected 'ideal' or 'realistic', got {type(plant).__name__}")
    return plant


def quadrotor(
    trajectory,
    *,
    plant: Optional[str] = None,
    seed: Optional[int] = None,
    config: ConfigLike = None,
    waypoints: Optional[str] = None,
    log: bool = True,
) -> SimResult:
    """Fly the on-manifold MPC along ``trajectory`` on the simulated quadrotor, as
    ``ommpc sim quadrotor --trajectory T [--plant P] [--seed S] [--config FILE] --json``.

    trajectory: a library name (``ommpc.reference.names()``), a trajectory or waypoint CSV file,
    or an ``ommpc.reference.Trajectory`` (e.g. from ``min_snap``). plant: ``"ideal"`` or
    ``"realistic"`` (default: the configuration's, realistic). waypoints: the CSV the
    ``min-snap`` trajectory reads (``--waypoints``).
    """
    text, name = _config_text(config)
    summary, arrays = _sim._quadrotor(
        os.fspath(trajectory) if isinstance(trajectory, os.PathLike) else trajectory, text, name, _plant(plant), _seed(seed), os.fspath(waypoints or ""), bool(log)
    )
    return SimResult(json.loads(summary), arrays)


def ugv(
    surface: str = "hills",
    path: str = "figure-eight",
    *,
    plant: Optional[str] = None,
    seed: Optional[int] = None,
    config: ConfigLike = None,
    log: bool = True,
) -> SimResult:
    """Drive the ground vehicle along ``path`` on ``surface``, as
    ``ommpc sim ugv --surface S --path P [--plant] [--seed] [--config] --json``."""
    text, name = _config_text(config)
    summary, arrays = _sim._ugv(
        os.fspath(surface), os.fspath(path), text, name, _plant(plant), _seed(seed), bool(log)
    )
    return SimResult(json.loads(summary), arrays)


def pendulum(
    *,
    plant: Optional[str] = None,
    seed: Optional[int] = None,
    config: ConfigLike = None,
    start_angle: Optional[float] = None,
    log: bool = True,
) -> SimResult:
    """The 3-D pendulum on S2 x R3 through both poles, as ``ommpc sim pendulum [--plant]
    [--seed] [--start-angle DEG] [--config] --json``; the log has one array per column of the
    generic loop's CSV (t, the states, inputs and metrics)."""
    if start_angle is not None:
        if isinstance(start_angle, bool) or not isinstance(start_angle, (int, float, np.number)):
            raise TypeError(f"start_angle: expected a number of degrees, got {start_angle!r:.60}")
        start_angle = float(start_angle)
    text, name = _config_text(config)
    summary, arrays = _sim._pendulum(text, name, _plant(plant), _seed(seed), start_angle, bool(log))
    return SimResult(json.loads(summary), arrays)


def slung_load(
    controllers: Optional[Sequence[str]] = None,
    *,
    plant: Optional[str] = None,
    seed: Optional[int] = None,
    config: ConfigLike = None,
    trajectory: Optional[str] = None,
    log: bool = True,
) -> List[SimResult]:
    """The quadrotor with a slung load, one run per controller (default: all of
    ``_ommpc.sim.slung_load_controllers()``), as ``ommpc sim slung-load --json``."""
    if isinstance(controllers, str):
        controllers = [controllers]
    text, name = _config_text(config)
    runs = _sim._slung_load(
        list(controllers or []), text, name, _plant(plant), _seed(seed), trajectory or "", bool(log)
    )
    return [SimResult(json.loads(s), a) for s, a in runs]


def compare(
    trajectories: Optional[Sequence[Any]] = None,
    controllers: Optional[Sequence[str]] = None,
    *,
    plant: Optional[str] = None,
    seed: Optional[int] = None,
    config: ConfigLike = None,
    log: bool = False,
) -> List[Dict[str, Any]]:
    """Every controller on every trajectory on the same plant and seed, as ``ommpc compare
    --json`` (without the report files): one dict per (trajectory, controller), trajectory-major,
    with the key ``"log"`` (dict of arrays) when ``log=True``. None: all trajectories of the
    library / all controllers (``controllers()``)."""
    if isinstance(trajectories, (str, os.PathLike)):
        trajectories = [trajectories]
    if isinstance(controllers, str):
        controllers = [controllers]
    trajs = [os.fspath(t) if isinstance(t, os.PathLike) else t for t in (trajectories or [])]
    text, name = _config_text(config)
    rows = _sim._compare(
        trajs, list(controllers or []), text, name, _plant(plant), _seed(seed), bool(log)
    )
    out = []
    for summary, arrays in rows:
        row = json.loads(summary)
        if log:
            row["log"] = arrays
        out.append(row)
    return out


def controllers() -> List[str]:
    """The controllers ``compare`` knows (ommpc, ommpc-sqp, euler-mpc, attitude-mpc, geometric)."""
    return list(_sim.controllers())


def resolved_config(config: ConfigLike = None, kind: str = "quadrotor") -> str:
    """The configuration after defaults, as the YAML ``ommpc sim ... --out`` writes to
    config.yaml (kind: ``"quadrotor"`` or ``"ugv"``); validates every key."""
    text, name = _config_text(config)
    if kind == "quadrotor":
        return _sim._resolved_quadrotor_config(text, name)
    if kind == "ugv":
        return _sim._resolved_ugv_config(text, name)
    raise ValueError(f"kind: expected 'quadrotor' or 'ugv', got {kind!r}")
