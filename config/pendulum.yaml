# The default configuration of `ommpc sim pendulum` (docs/cli.md): the run (sim:), the model
# (model:), the reference (reference:), the controller (mpc:) and the plant (plant:).
# `ommpc sim pendulum --keys` lists every key with its range.
sim:
  plant: ideal             # ideal | realistic
  seed: 1                  # of the realistic plant's noise
  duration: 10.0           # s
  start_angle_deg: 90.0    # initial error from the reference (at its north pole), deg
  period: 0.01             # s: the control period (100 Hz)
  settle_time: 1.5         # s: the tracking error is scored after it

model:
  gravity_over_length: 0.0 # g / l, 1/s^2 (0: a pointing device without gravity)

reference:                 # q = Rz(psi) (sin phi, 0, cos phi), phi = Omega t + a sin(nu t), psi = b sin(mu t)
  meridian_rate: 2.0       # Omega, rad/s
  wobble: 0.3              # a, rad
  wobble_rate: 1.5         # nu, rad/s
  swing: 0.6               # b, rad
  swing_rate: 0.7          # mu, rad/s

mpc:
  horizon: 30              # N
  dt: 0.01                 # s, the prediction step
  q_angle: 1000.0          # stage weight on the direction error (rad^2)
  q_rate: 1.0              # on the rate error
  r: 0.01                  # on the input deviation
  terminal_scale: 10.0     # P = terminal_scale * Q
  accel_max: 40.0          # rad/s^2, bound on each input
  discretization: midpoint # euler | midpoint
  latency_compensation: true

plant:
  substeps: 10             # RK4 steps per control period
  actuator_lag: 0.02       # s, first-order lag of the input (realistic)
  latency: 0.005           # s (realistic)
  disturbance: 0.5         # rad/s^2, std of the disturbance acceleration (realistic)
  sensor_angle_deg: 0.05   # deg, std of the direction noise (realistic)
  sensor_rate: 0.01        # rad/s, std of the rate noise (realistic)
