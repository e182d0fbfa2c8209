# Ground-vehicle constraint scenario (docs/constraints.md): the road loop at 3 m/s (the paper's
# 2.4 m/s plus 25 %) with the lateral acceleration |v_x w_z| of the command kept below 0.8 m/s^2
# (unconstrained it reaches 1.0 m/s^2). Run:
#   ommpc sim ugv --surface road --path road-loop --config examples/constraints/road.yaml --plot \
#       --out out/road
mpc:
  speed_max: 10.0
  yaw_rate_max: 3.0
  lateral_accel_max: 0.8
sim:
  speed: 3.0
