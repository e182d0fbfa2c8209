# A 1 s horizon (N = 40 at 25 ms) for large errors (docs/mpc.md, "Iterating the linearization"):
#   ommpc compare -t step -c config/long-horizon.yaml --controllers ommpc-sqp,attitude-mpc
# Set-point steps and recoveries need to see past the manoeuvre they start; on the aerobatic
# trajectories the default 20 x 10 ms tracks a little closer (docs/tracking.md).
mpc:
  horizon: 40
  dt: 0.025
