"""The robots and their on-manifold MPC controllers.

* ``Quadrotor(gravity=9.81, frame="enu-flu", thrust_min=0.5, thrust_max=39.0, rate_max=14.0,
  hover_throttle=0.5)``: states (10,) = (p, v, quaternion w x y z), inputs (4,) = (a_T, w).
* ``GroundVehicle(surface)``: states (3,) = (x, y, yaw), inputs (2,) = (v_x, w_z).
* ``QuadrotorRateLoop(quadrotor, tau_rate=0.03, tau_thrust=0.02, tau_yaw=0)``: the quadrotor
  with its rate loop and thrust lag (tau_yaw: the yaw axis's time constant, 0 for tau_rate),
  states (14,) = (p, v, quaternion w x y z, body rate, a_T).
* ``Pendulum(gravity_over_length=0)``: the 3-D pendulum on S2 x R3, states (6,) = (q, w).
* ``SlungLoad(quad_mass=1, load_mass=0.4, cable_length=1, ...)``: states (16,) = load p, v,
  quadrotor quaternion (w, x, y, z), cable direction q, its rate w; inputs (4,).
* ``QuadrotorMpc(model, **settings)``, ``GroundVehicleMpc``, ``QuadrotorRateLoopMpc``, ``PendulumMpc``, ``SlungLoadMpc``: the C++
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
    "QuadrotorRateLoop",
    "QuadrotorRateLoopMpc",
    "Pendulum",
    "PendulumMpc",
    "SlungLoad",
    "SlungLoadMpc",
    "StepResult",
    "paper_state_weight",
    "paper_input_weight",
]
export(__name__, globals(), _ommpc.models, _NAMES)

__all__ = list(_NAMES)
