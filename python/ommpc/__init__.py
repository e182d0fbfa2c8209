"""ommpc: on-manifold model predictive control, from Python.

The C++ library (manifolds, models, the on-manifold MPC, references, closed-loop simulations)
through pybind11, with NumPy arrays in and out:

* ``ommpc.manifold``: ``SO3``, ``S2``, ``SO2``, ``Surface`` (boxplus, boxminus, oplus, Exp/Log,
  G_x/G_f), the C++ conventions; rotations are quaternions ``(w, x, y, z)``, scalar first.
* ``ommpc.models``: ``Quadrotor``, ``GroundVehicle`` and their controllers ``QuadrotorMpc``,
  ``GroundVehicleMpc`` (settings as keyword arguments; ``step()`` returns a ``StepResult``).
* ``ommpc.reference``: the trajectory library, trajectory files, min-snap, flatness references,
  planar paths.
* ``ommpc.sim``: ``quadrotor()``, ``ugv()``, ``compare()``: the command line's closed loops,
  configured by the same YAML reader (a config dict is read as a YAML document).
* ``ommpc.sweep``: Monte Carlo campaigns on Dask distributed (``python3 -m ommpc.sweep SPEC``).

Errors are the C++ ones: ``ommpc.Error`` (a ``RuntimeError``) and its subclasses
``NonFiniteError``, ``NotOnManifoldError``, ``DomainError``, ``ConfigError``, ``IoError``, with the
C++ messages. Arrays of the wrong shape raise ``ValueError``, of the wrong dtype ``TypeError``.
See docs/python.md.
"""

from ._ommpc import (  # noqa: F401
    ConfigError,
    DomainError,
    Error,
    IoError,
    NonFiniteError,
    NotOnManifoldError,
    __version__,
)
from . import manifold, models, reference, sim, sweep  # noqa: F401
from .sim import compare  # noqa: F401

__all__ = [
    "Error",
    "NonFiniteError",
    "NotOnManifoldError",
    "DomainError",
    "ConfigError",
    "IoError",
    "manifold",
    "models",
    "reference",
    "sim",
    "sweep",
    "compare",
    "__version__",
]
