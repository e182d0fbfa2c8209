# A 200-run campaign (examples/python/campaign.py, docs/python.md "Campaigns"): 50 draws of the
# plant's mass, inertia, motor time constant, latency and position noise, each flown by the
# on-manifold MPC and the geometric controller along two aerobatic trajectories.
name: robustness
seed: 7
runs: 50
trajectories: [helix-flips, accelerating-circle]
controllers: [ommpc, geometric]
plant: realistic
config:
  sim: {settle: 0.5}
parameters:
  plant.mass: {uniform: [0.9, 1.4]}                 # kg (nominal 1.1)
  plant.inertia: {scale: [0.7, 1.3], nominal: [0.010, 0.010, 0.018]}
  plant.motor.tau_up: {uniform: [0.01, 0.04]}       # s (nominal 0.015)
  plant.latency: {uniform: [0.0, 0.03]}             # s (nominal 0.01)
  plant.noise.position: {choice: [0.002, 0.005, 0.02]}
