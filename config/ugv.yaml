# The default configuration of `ommpc sim ugv` (docs/cli.md): the controller (mpc:), the run
# (sim:), how surface files are read (surface:) and the realistic plant (plant:).
mpc:
  horizon: 45              # N (the paper's)
  dt: 0.02                 # s: 50 Hz
  q: [10.0, 10.0, 10.0]    # stage weight on (dp in the surface's chart, dpsi)
  r: [0.5, 0.5]            # on (dv_x, dw_z)
  p: [10.0, 10.0, 10.0]    # terminal
  defect: true
  latency_compensation: true  # predict the estimate over plant.latency
  speed_min: -1.0          # m/s, QP bounds on v_x
  speed_max: 5.0
  yaw_rate_max: 1.5        # rad/s
  lane_half_width: 0.0     # m: |lateral offset from the reference| (0: none; docs/constraints.md)
  lateral_accel_max: 0.0   # m/s^2: |v_x w_z| (0: none)
  constraint_soft_weight: 10000.0  # L1 weight of a lane violation per stage (0: hard)
  linearize: auto          # reference | plan | auto (plan with the lane)

sim:
  plant: realistic         # ideal | realistic
  seed: 1
  speed: 2.4               # m/s, v_x^d (the paper's)
  loops: 1                 # laps of a closed path
  settle: 0.0              # s after the path's end (the reference stops dead there)
  diverge_distance: 5.0    # m

surface:                   # reading surface files given to --surface
  pgm_scale: 0.001         # m per count of a PGM heightmap
  pgm_offset: 0.0          # m added to the heights
  pgm_origin: [-40.0, -40.0]  # m, (x, y) of the first sample
  pgm_spacing: 0.5         # m between samples
  fit_spacing: 0.5         # m, grid spacing of the ground fitted to a point cloud

# Parameters of the realistic ground-vehicle plant (ommpc::sim::UgvPlant): a small skid-steer /
# Mecanum-wheel chassis (the size of the paper's DJI RoboMaster) driving on a surface z = F(x, y)
# with the MPC's input u = (v_x, w_z), longitudinal speed and yaw rate about the surface normal.
# These are the values compiled into UgvPlantParams; a configuration file may override any subset
# of them. Unknown keys, wrong types and out-of-range values are errors naming file, line and
# key. See docs/ugv-simulator.md for the models and where the numbers come from.
plant:
  integrator_rate: 500.0   # Hz, RK4 on (x, y, heading, speed, yaw rate) (>= 200)
  latency: 0.03            # s, from command() to the chassis acting on it (serial link + drive)
  kinematics: model        # model: heading rate = beta * w_z, the MPC's own eq. 18c |
                           # exact: w_z is the true rotation rate about the normal (rolling)

  speed:                   # first-order lag on the (clipped) speed command
    time_constant: 0.3     # s (wheel-speed loop and chassis inertia)
    max: 3.0               # m/s, |v| bound forwards and backwards (RoboMaster EP: 3.5 m/s)
    max_acceleration: 2.0  # m/s^2 while |v| grows
    max_deceleration: 3.0  # m/s^2 while |v| shrinks (braking)

  yaw_rate:                # first-order lag on the (clipped) yaw-rate command
    time_constant: 0.1     # s
    max: 3.0               # rad/s (about 170 deg/s)

  slip:                    # lateral velocity along the body y axis, tangent to the surface
    sigma: 0.015           # m/s at reference_speed (proportional to |v|; none at rest)
    reference_speed: 1.0   # m/s
    correlation_time: 0.5  # s, of the Ornstein-Uhlenbeck process
    lateral_acceleration_gain: 0.01  # s: outward drift = gain * v * w_z (1 cm/s at 1 m/s, 1 rad/s)

  localization:            # estimate = truth + bias + white noise; biases drawn once per seed
    position: 0.02         # m per axis (x, y); z is F at the noisy (x, y)
    position_bias: 0.03    # m
    heading: 0.005         # rad
    heading_bias: 0.01     # rad
