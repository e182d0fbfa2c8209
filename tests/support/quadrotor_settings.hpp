#pragma once
// The quadrotor MPC settings several tests start from: the paper's weights (Q = P), its input
// bounds, Δt = 10 ms and the midpoint discretization.
#include "ommpc/models/instances.hpp"
#include "ommpc/models/quadrotor.hpp"

namespace ommpc::testing {

inline OnManifoldMpc<models::Quadrotor>::Settings paperQuadrotorSettings(const models::Quadrotor& q,
                                                                         int N) {
  OnManifoldMpc<models::Quadrotor>::Settings s;
  s.horizon = N;
  s.dt = 0.01;
  s.Q = models::paperStateWeight();
  s.P = s.Q;
  s.R = models::paperInputWeight();
  s.uMin = q.inputLowerBound();
  s.uMax = q.inputUpperBound();
  s.discretization = Discretization::Midpoint;
  return s;
}

}  // namespace ommpc::testing
