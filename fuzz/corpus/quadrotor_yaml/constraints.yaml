mpc:
  horizon: 40
  dt: 0.025
  linearize: plan
  constraints:
    tilt_max: 35.0
    speed_max: 4.0
    floor: 0.2
    geofence_min: [-5.0, -5.0, 0.0]
    geofence_max: [5.0, 5.0, 4.0]
    cylinders: [0.0, 1.55, 0.25, 2.0, 0.0, 0.3]
    spheres: [0.0, 1.0, 1.0, 0.3]
    margin: 0.1
    soft_weight: 10000.0
    thrust_rate_max: 100.0
    body_rate_rate_max: 100.0
