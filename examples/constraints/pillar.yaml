# Keep-out scenario (docs/constraints.md): the helix of helix.csv with a vertical pillar of radius
# 0.25 m whose axis stands 5 cm outside the reference at 90° (x = 0, y = 1.55 m): the reference
# passes through it on both turns. The MPC keeps 0.1 m more than the radius (margin), the thrust
# axis within 35° of the vertical, looks 1 s ahead (N = 40 steps of 25 ms) and plans about its
# rolled-out plan (mpc.linearize: plan, the default). Run:
#   ommpc sim quadrotor --trajectory examples/constraints/helix.csv \
#       --config examples/constraints/pillar.yaml --plot --out out/pillar
mpc:
  horizon: 40
  dt: 0.025
  constraints:
    tilt_max: 35.0
    cylinders: [0.0, 1.55, 0.25]
    margin: 0.1
