# The default configuration of `ommpc sim slung-load` (docs/cli.md): the run (sim:), the model
# (model:), the load's trajectory (reference:), the load-aware MPC (mpc:), the plain quadrotor
# MPC that ignores the load (unaware:) and the plant (plant:).
# `ommpc sim slung-load --keys` lists every key with its range.
sim:
  plant: ideal               # ideal | realistic
  trajectory: figure-eight   # figure-eight | transfer
  seed: 1                    # of the realistic plant's noise
  period: 0.01               # s: the control period (100 Hz)

model:                       # both controllers and the plant use these
  quad_mass: 1.0             # m_Q, kg
  load_mass: 0.4             # m_L, kg
  cable_length: 1.0          # L, m

reference:
  height: 3.0                # load altitude, m
  hover_time: 1.0            # s of hover before the motion
  size: 2.0                  # figure eight: p = (a sin phi, (a/2) sin 2 phi), a in m
  speed: 2.0                 # figure eight: peak load speed, m/s
  loops: 2                   # figure eight: times around
  ramp_time: 2.0             # figure eight: speed ramp in and out, s
  distance: 3.0              # transfer: each leg (x, then y: a 90 deg turn), m
  transfer_time: 2.5         # transfer: each leg, s
  overlap: 0.3               # transfer: the second leg starts this fraction of a leg early
  settle_time: 4.0           # s of hover after the motion (residual swing from 1 s into it)

mpc:                         # load-aware: the state R3 x R3 x SO3 x S2 x R3 (14 error coordinates)
  horizon: 40                # N
  dt: 0.02                   # s: 0.8 s of prediction, 40 % of the swing period 2 pi sqrt(L/g)
  q_pos: 2000.0              # weights on the load position, velocity, attitude, cable direction
  q_vel: 20.0                # and cable rate errors (a 27-point grid on the realistic plant,
  q_att: 10.0                # docs/slung-load.md)
  q_cable: 200.0
  q_cable_rate: 20.0
  r_thrust: 0.2
  r_rate: 0.5
  terminal_scale: 5.0        # P = terminal_scale * Q
  discretization: midpoint   # euler | midpoint
  latency_compensation: true

unaware:                     # the quadrotor-only MPC (R3 x R3 x SO3), total mass known
  horizon: 20
  dt: 0.01
  q_pos: 30.0                # a 24-point grid on the ideal plant (docs/slung-load.md); the
  q_vel: 5.0                 # quadrotor's drag-free defaults (19000, 17.6, 35.1) swing the load more
  q_att: 10.0
  r_thrust: 0.22
  r_rate: 0.854

plant:
  substeps: 10               # RK4 steps per control period
  thrust_lag: 0.02           # s (realistic, like the rest of this section)
  rate_lag: 0.03             # s
  latency: 0.005             # s
  quad_drag: 0.1             # N s/m, linear air drag neither controller models
  load_drag: 0.05            # N s/m
  sensor_pos: 0.003          # m
  sensor_vel: 0.01           # m/s
  sensor_att_deg: 0.1        # deg
  sensor_cable_deg: 0.2      # deg
  sensor_cable_rate: 0.01    # rad/s
