# The default configuration of `ommpc sim quadrotor` (docs/cli.md): the controller (mpc:), the run
# (sim:) and the realistic plant (plant:). Any subset may be given in a --config file.
mpc:
  horizon: 20              # N: prediction steps (docs/tracking.md: why 20 x 10 ms)
  dt: 0.01                 # s: the prediction step
  rate: 400.0              # Hz: the control rate (0: one solve per dt, the paper's 100 Hz)
  discretization: midpoint # euler (the paper's x + dt f) | midpoint (second order on the manifold)
  model: auto              # auto | kinematic | rate-loop (auto: rate-loop on the realistic plant,
                           # kinematic on the ideal one)
  tau_rate: 0.03           # s: rate-loop time constant of the rate-loop model (ommpc identify)
  tau_thrust: 0.02         # s: collective-thrust time constant of the rate-loop model
  tau_yaw: 0.0             # s: yaw-rate time constant of the rate-loop model (0: tau_rate)
  drag: auto               # 1/s: linear rotor drag D = diag(dx, dy, dz) (dx = dy) of the MPC's
                           # model and of the flatness reference every controller tracks; auto:
                           # the realistic plant's plant.drag.linear (what ommpc identify fits
                           # from a log), none on the ideal plant; [0, 0, 0]: the paper's model
  weights: default         # default | paper | paper-ab | paper-c | custom (paper: the paper's
                           # choice per trajectory, paper-c on accelerating-circle, polynomial
                           # and min-snap, paper-ab elsewhere; default: found by ommpc tune)
  q: [15000.0, 15000.0, 15000.0, 40.0, 40.0, 40.0, 80.0, 80.0, 80.0]  # with weights: custom
  r: [0.5, 0.6, 0.6, 0.6]
  p: [15000.0, 15000.0, 15000.0, 40.0, 40.0, 40.0, 80.0, 80.0, 80.0]
  q_inner: [1.0, 1.0, 1.0, 1.0]  # with weights: custom, on (omega_x, omega_y, omega_z, a_T) errors
  defect: true             # handle the reference defect c_k (false: the paper's QP exactly)
  latency_compensation: true  # predict the estimate over plant.latency with the commands in flight
  thrust_min: 0.5          # m/s^2: bounds of the QP on a_T
  thrust_max: 39.0         # m/s^2 (about 4 g)
  rate_max: 12.0           # rad/s per body axis
  linearize: plan          # plan (one real-time iteration about the shifted, rolled-out plan)
                           # | reference (the paper's, along the reference) | auto (plan with a
                           # state constraint or iterations > 1; reference otherwise)
  iterations: 1            # linearizations per control step: 1 (real-time iteration) or more
                           # (SQP about the plan, docs/mpc.md)
  line_search: true        # the SQP's backtracking on the nonlinear rollout (false: full steps)
  constraints:             # robot constraints of the MPC (docs/constraints.md); none by default
    tilt_max: 0.0          # deg: angle between the thrust axis and up (0: none)
    speed_max: 0.0         # m/s: |v| (0: none)
    # floor: 0.0           # m: lowest altitude z (absent: none)
    # geofence_min: [-5.0, -5.0, 0.0]  # m: box geofence, both corners or none
    # geofence_max: [5.0, 5.0, 4.0]
    # cylinders: [1.0, 0.0, 0.3]       # vertical keep-out pillars: x, y, radius per pillar (m)
    # spheres: [0.0, 1.0, 1.0, 0.3]    # keep-out balls: x, y, z, radius per ball (m)
    margin: 0.0            # m added to every keep-out radius in the MPC (not in the report)
    soft_weight: 10000.0   # L1 weight of a violation per row and stage (0: hard constraints)
    thrust_rate_max: 0.0   # m/s^3: |d a_T/dt| of the command (0: none)
    body_rate_rate_max: 0.0  # rad/s^2: |d omega/dt| of the command per axis (0: none)
    motor_thrust: false    # true: the X mixer's motor thrusts inside [motor.thrust_min,
                           # motor.thrust_max] at every stage (rate-loop model only)
    motor:                 # the vehicle of those rows (defaults: the realistic plant's)
      thrust_min: 0.3      # N per motor
      thrust_max: 12.1     # N per motor
      arm_length: 0.17     # m, centre to motor axis
      mass: 1.1            # kg
      inertia: [0.01, 0.01, 0.018]  # J_x, J_y, J_z, kg m^2
      torque_gain: 1.0     # k in the torque k J T_w^-1 (w_c - w)
      gyroscopic: true     # add w x J w to the torque
      margin: 0.0          # N taken off both ends of the thrust range

sim:
  plant: realistic         # ideal (the MPC's own model) | realistic (below)
  seed: 1                  # noise of the estimate and gyro; runs are deterministic per seed
  settle: 0.5              # s flown after the trajectory's end, reference held
  diverge_distance: 5.0    # m: a position error above it ends the run as diverged (exit code 3)

# Parameters of the realistic quadrotor plant (ommpc::sim::QuadrotorPlant), a 1.1 kg
# X-configuration quadrotor able to produce about 4.5 g of collective thrust. These are the
# values compiled into QuadrotorPlantParams; a configuration file may override any subset of
# them. Unknown keys, wrong types and out-of-range values are errors naming file, line and key.
# Frames: ENU world, FLU body. See docs/simulator.md for the models and where the numbers come
# from.
plant:
  mass: 1.1                          # kg
  gravity: 9.81                      # m/s^2
  inertia: [0.010, 0.010, 0.018]     # kg m^2: Jxx, Jyy, Jzz (typical of a 450-size frame)
  inertia_products: [0.0, 0.0, 0.0]  # kg m^2: Jxy, Jxz, Jyz (full inertia; zero = principal axes)
  integrator_rate: 2000.0            # Hz, RK4 on the manifold (>= 1000)
  latency: 0.01                      # s, from command() to the rate loop using the command

  motor:                   # first-order thrust lag per motor, clipped to [thrust_min, thrust_max]
    thrust_min: 0.3        # N per motor (idle)
    thrust_max: 12.1       # N per motor: 4 * 12.1 N / 1.1 kg = 44 m/s^2 = 4.5 g
    tau_up: 0.015          # s, time constant while the thrust rises (motor torque spins it up)
    tau_down: 0.025        # s, while it falls (only propeller drag brakes it)

  mixer:                   # PX4 quad X: 1 front-right, 2 rear-left (CCW), 3 front-left, 4 rear-right (CW)
    arm_length: 0.17       # m, centre to motor axis
    yaw_moment_coefficient: 0.016  # m, rotor drag torque per unit thrust (c_Q / c_T)

  rate_controller:         # PX4-like body-rate PID, in angular-acceleration units (torque = J * ...)
    rate: 400.0            # Hz
    p: [50.0, 50.0, 20.0]  # 1/s: roll/pitch by pole placement on the motor lag (wn = 50 rad/s)
    i: [67.0, 67.0, 10.0]  # 1/s^2: PX4's I/P ratios (0.2/0.15 roll/pitch, 0.1/0.2 yaw)
    d: [0.6, 0.6, 0.0]     # -: derivative on the measured rate (damping ratio 0.8 with p)
    integrator_limit: [30.0, 30.0, 10.0]  # rad/s^2, anti-windup clamp of the integral term
    feedforward: [0.0, 0.0, 0.0]          # 1/s, commanded-rate feed-forward (PX4 MC_*RATE_FF)
    d_cutoff: 30.0                        # Hz, low-pass on the D term (PX4 MC_DTERM_CUTOFF)
    inertia_feedforward: false            # add J * d(commanded rate)/dt
    gyroscopic_feedforward: true          # add w x J w

  drag:                    # rotor drag, linear in the body-frame velocity (Faessler et al. 2018)
    linear: [0.4, 0.4, 0.1]  # 1/s per unit mass: a_drag = -R D R^T v
    induced: 0.0             # s/m: extra horizontal drag proportional to the thrust, -k a_T v_xy

  noise:                   # estimate = truth + bias + white noise; biases drawn once per seed
    position: 0.005        # m
    position_bias: 0.01    # m
    velocity: 0.02         # m/s
    velocity_bias: 0.01    # m/s
    attitude: 0.003        # rad
    attitude_bias: 0.005   # rad
    gyro: 0.01             # rad/s per rate-loop sample (what the rate controller sees)
    gyro_bias: 0.003       # rad/s

  envelope:                # leaving it is an error (the simulation diverged), never a NaN
    max_position: 10000.0  # m
    max_speed: 500.0       # m/s
    max_rate: 200.0        # rad/s
