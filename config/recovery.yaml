# The configuration of the recovery study (docs/large-errors.md):
#   ommpc sim quadrotor --scenario recovery -c config/recovery.yaml
# Recovering from any attitude needs a horizon longer than a flip (about 0.3 s at 12 rad/s) and
# weights that put the vehicle upright and slow before they pull it to the target: N = 40 at
# 25 ms (1 s) and position weights near the velocity and tilt weights (the tracking default,
# 15000 on position, makes the MPC flip again to brake). Yaw matters least. The floor z = 0 is
# added by the study as a soft state constraint (mpc.constraints.floor).
mpc:
  horizon: 40
  dt: 0.025
  weights: custom
  q: [100.0, 100.0, 100.0, 40.0, 40.0, 40.0, 40.0, 40.0, 2.0]
  p: [100.0, 100.0, 100.0, 40.0, 40.0, 40.0, 40.0, 40.0, 2.0]
  r: [0.5, 0.6, 0.6, 0.6]
