# Keep-out scenario (docs/constraints.md): the helix of helix.csv with a vertical pillar of radius
# 0.25 m whose axis stands 5 cm outside the reference at 90° (x = 0, y = 1.55 m): the reference
# passes through it on both turns. The MPC keeps 0.1 m more than the radius (margin), the thrust
# axis within 35° of the vertical, looks 1 s ahead (N = 40 steps of 25 ms) and plans about its
# rolled-out plan (mpc.linearize: plan, the default). Run:
#   ommpc sim quadrotor --trajectory examples/constraints/helix.csv \
#       --config examples/constraints/pillar.yaml --plot --out out/pillar
#
# The weights are the tracking defaults with 0.35 x their position weights: the soft keep-out
# (L1, weight 1e4 per row and stage) is exact only while it outweighs what tracking the
# reference through the pillar gains, and the defaults' 21400 on position press through it
# (clearance -0.027 m); a larger soft weight makes the swerve too violent for the rate loop.
mpc:
  horizon: 40
  dt: 0.025
  weights: custom
  q: [7500.0, 7500.0, 13400.0, 40.1, 40.1, 81.1, 162.0, 162.0, 114.0]
  p: [7500.0, 7500.0, 13400.0, 40.1, 40.1, 81.1, 162.0, 162.0, 114.0]
  r: [0.22, 1.54, 1.54, 3.11]
  q_inner: [0.217, 0.217, 0.217, 0.217]
  constraints:
    tilt_max: 35.0
    cylinders: [0.0, 1.55, 0.25]
    margin: 0.1
