# The paper's configuration (Sec. V of on-manifold MPC; docs/tracking.md, "Ablation", column
# "paper"): N = 8 steps of 10 ms, one solve per step (100 Hz), the first-order step x + dt f, the
# kinematic model (thrust and body rates act at once) without rotor drag, the paper's weights per
# trajectory, and the error system linearized along the reference. Run:
#   ommpc sim quadrotor --trajectory helix-flips --config config/paper.yaml
mpc:
  horizon: 8
  dt: 0.01
  rate: 0.0
  discretization: euler
  model: kinematic
  drag: [0, 0, 0]
  weights: paper
  linearize: reference
