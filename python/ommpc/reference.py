"""References: the trajectory library, trajectory files, min-snap through waypoints, the
quadrotor's flatness reference, planar paths and the ground vehicle's reference.

* ``names()``, ``trajectory(name_or_file)``, ``read_trajectory_file(path)``,
  ``min_snap(waypoints, ...)``: ``Trajectory`` objects (``evaluate(t)``, ``sample(times)``).
* ``QuadrotorReference(trajectory, model)``: ``sample(t)``, ``sample_many(times)``,
  ``window(t0, N, dt)`` (the MPC's reference window).
* ``path(name_or_file)``, ``Path2d(waypoints, closed)``, ``GroundVehicleReference(path, model,
  speed)``.
"""

from . import _ommpc
from ._util import export

_NAMES = [
    "Trajectory",
    "MinSnapTrajectory",
    "QuadrotorReference",
    "Path2d",
    "GroundVehicleReference",
    "names",
    "trajectory",
    "read_trajectory_file",
    "min_snap",
    "path",
]
export(__name__, globals(), _ommpc.reference, _NAMES)

__all__ = list(_NAMES)
