, the paper's 100 Hz)
  discretization: midpoint # euler (the paper's x + dt f) | midpoint (second order on the manifold)
  model: auto              # auto | kinematic | rate-loop (auto: rate-loop on the realistic plant,
                           # kinematic on the ideal one)
  tau_rate: 0.03           # s: rate-loop time constant of the rate-loop model (ommpc identify)
  tau_thrust: 0.02         # s: collective-thrust time constant of the rate-loop model
  weights: default         # default | paper | paper-ab | paper-c | custom (paper: the paper's
         ‡ﬂ                # choice per trajectory, paper-c on accelerating-circle, polyåêíñûìıﬂ                          # and min-snap, paper-ab elsewhere; default: found by ommpc tune)
  q: [15000.0, 15000.0, 15000.0, 40.0, 40.0, 40.0, 80.0mprate_c: nt # euler nc2