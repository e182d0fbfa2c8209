# ommpc sim quadrotor: the resolved configuration of this run
sim:
  plant: realistic
  seed: 1
  settle: 0.5
  diverge_distance: 5.0
mpc:
  horizon: 8
  dt: 0.01
  rate: 400.0
  discretization: midpoint
  model: rate-loop
  tau_rate: 0.03
  tau_thrust: 0.02
  weights: auto
  q: [15000.0, 15000.0, 15000.0, 40.0, 40.0, 40.0, 80.0, 80.0, 80.0]
  r: [0.5, 0.6, 0.6, 0.6]
  p: [15000.0, 15000.0, 15000.0, 40.0, 40.0, 40.0, 80.0, 80.0, 80.0]
  q_inner: [1.0, 1.0, 1.0, 1.0]
  defect: true
  latency_compensation: true
  thrust_min: 0.5
  thrust_max: 39.0
  rate_max: 12.0
plant:
  mass: 1.1
  gravity: 9.81
  inertia: [0.01, 0.01, 0.018]
  inertia_products: [0.0, 0.0, 0.0]
  integrator_rate: 2000.0
  latency: 0.01
  motor:
    thrust_min: 0.3
    thrust_max: 12.1
    tau_up: 0.015
    tau_down: 0.025
  mixer:
    arm_length: 0.17
    yaw_moment_coefficient: 0.016
  rate_controller:
    rate: 400.0
    p: [50.0, 50.0, 20.0]
    i: [67.0, 67.0, 10.0]
    d: [0.6, 0.6, 0.0]
    integrator_limit: [30.0, 30.0, 10.0]
    feedforward: [0.0, 0.0, 0.0]
    d_cutoff: 30.0
    inertia_feedforward: false
    gyroscopic_feedforward: true
  drag:
    linear: [0.4, 0.4, 0.1]
    induced: 0.0
  noise:
    position: 0.005
    position_bias: 0.01
    velocity: 0.02
    velocity_bias: 0.01
    attitude: 0.003
    attitude_bias: 0.005
    gyro: 0.01
    gyro_bias: 0.003
  envelope:
    max_position: 10000.0
    max_speed: 500.0
    max_rate: 200.0
