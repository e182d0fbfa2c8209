# a misspelt key (cli.sim_slung_load_bad_config)
model:
  load_mass: 0.4
  cable_lenght: 1.0
