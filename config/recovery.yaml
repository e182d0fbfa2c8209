# The configuration of the recovery study (docs/large-errors.md):
#   ommpc sim quadrotor --scenario recovery -c config/recovery.yaml
# Recovering from any attitude needs a horizon longer than a flip (about 0.3 s at 12 rad/s) and
# weights that put the vehicle upright and slow before they pull it to the target: N = 40 at
# 25 ms (1 s) and position weights near the velocity and tilt weights (the tracking default,
# 15000 on position, makes the MPC flip again to brake). Yaw matters least. The floor z = 0 is
# added by the study as a soft state constraint (mpc.constraints.floor).
# Rate-loop time constants tuned for a recovery, where the mixer saturates: roll and pitch
# slower than in tracking (45 ms), yaw hardly responding (3 s: its torque is what roll, pitch and
# thrust leave). `ommpc identify` on recovery logs gives 72.5-75.5 ms and 2.8-2.9 s (75 ms
# recovered fewer starts than 45); the tracking values (30 ms for every axis) recover 95.9 % of
# the study's starts, these 97.4 % (without the motor rows below; docs/large-errors.md).
# The motors: a flip at full torque takes one side of the motors to their maximum and the other
# to their minimum, and the mixer serves roll and pitch before thrust. The motor-thrust rows
# (mpc.constraints.motor_thrust, the realistic plant's motors) let the MPC plan within that, and
# with them the collective and body-rate bounds go up to what the vehicle has (43 of 44 m/s^2,
# 20 rad/s): 99.1 % for ommpc-sqp, measured with the solver's subproblem cap at 300
# (docs/large-errors.md).
mpc:
  horizon: 40
  dt: 0.025
  tau_rate: 0.045
  tau_yaw: 3.0
  thrust_max: 43.0
  rate_max: 20.0
  constraints:
    motor_thrust: true
  weights: custom
  q: [100.0, 100.0, 100.0, 40.0, 40.0, 40.0, 40.0, 40.0, 2.0]
  p: [100.0, 100.0, 100.0, 40.0, 40.0, 40.0, 40.0, 40.0, 2.0]
  r: [0.5, 0.6, 0.6, 0.6]
