sim:
  plant: realistic
mpc:
  dt: fast
