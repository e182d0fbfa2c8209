# Tilt-limit scenario (docs/constraints.md): the built-in min-snap trajectory with the thrust axis
# kept within 30° of the vertical (a camera drone; unconstrained the vehicle tilts to 35.8°), plus
# limits on how fast the commands may change: 100 m/s^3 on the collective thrust and 100 rad/s^2 on
# each body rate. Run:
#   ommpc sim quadrotor --trajectory min-snap --config examples/constraints/tilt.yaml --plot \
#       --out out/tilt
mpc:
  constraints:
    tilt_max: 30.0
    thrust_rate_max: 100.0
    body_rate_rate_max: 100.0
