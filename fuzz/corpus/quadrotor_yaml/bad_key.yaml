mpc:
  horizon: 8
  horizn: 9
