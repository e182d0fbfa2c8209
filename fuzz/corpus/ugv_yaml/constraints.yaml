mpc:
  speed_max: 10.0
  yaw_rate_max: 3.0
  lane_half_width: 0.1
  lateral_accel_max: 0.8
  constraint_soft_weight: 10000.0
  linearize: plan
sim:
  speed: 3.0
