name: throughput
seed: 5
runs: 16
trajectories: [helix-flips]
controllers: [ommpc]
plant: realistic
config: {sim: {settle: 0.5}}
parameters:
  plant.mass: {uniform: [0.9, 1.3]}
  plant.latency: {uniform: [0.0, 0.02]}
