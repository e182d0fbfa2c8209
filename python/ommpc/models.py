"""The robots and their on-manifold MPC controllers.

* ``Quadrotor(gravity=9.81, frame="enu-flu", thrust_min=0.5, thrust_max=39.0, rate_max=14.0,
  hover_throttle=0.5)``: states (10,) = (p, v, quaternion w x y z), inputs (4,) = (a_T, w).
* ``GroundVehicle(surface)``: states (3,) = (x, y, yaw), inputs (2,) = (v_x, w_z).
* ``QuadrotorMpc(model, **settings)``, ``GroundVehicleMpc(model, **settings)``: the C++
  ``OnManifoldMpc`` with its settings as keyword arguments; ``step(x, xd, ud)`` and
  ``step_reference(x, t, reference)`` return a ``StepResult`` (``u``, ``status``, ``ok``,
  ``fallback``, ``plan``, ``predicted``, ``iterations``, ``timing``).
* ``paper_state_weight()``, ``paper_input_weight()``: the paper's diagonal weights.
"""

from . import _ommpc
from ._util import export

_NAMES = [
    "Quadrotor",
    "GroundVehicle",
    "QuadrotorMpc",
    "GroundVehicleMpc",
    "StepResult",
    "paper_state_weight",
    "paper_input_weight",
]
export(__name__, globals(), _ommpc.models, _NAMES)

__all__ = list(_NAMES)
