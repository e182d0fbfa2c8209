# a horizon out of range (cli.sim_pendulum_bad_config)
mpc:
  horizon: 0
