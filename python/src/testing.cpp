// ommpc._ommpc._testing: closed loops run entirely in C++, the reference the test suite compares
// the Python-driven loops against (python/tests/test_mpc.py). Not part of the public API.
#include "common.hpp"
#include "ommpc/models/instances.hpp"
#include "ommpc/reference/flatness.hpp"
#include "ommpc/reference/registry.hpp"

namespace ommpc::py {

namespace {

// The on-manifold MPC (paper weights, the model's bounds, N, dt) flying the model itself
// (x <- x (+) dt f(x, u)) along a library trajectory from the reference at t0 displaced by
// `offset` (dp). Window mode: the reference window is sampled at t0 + k dt and handed to
// step(x, xd, ud); reference mode: step(x, t, ref). Returns (U (steps, 4), X (steps + 1, 10),
// the last step's predicted states (N + 1, 10)).
pyb::tuple quadrotorClosedLoop(const std::string& trajectory, int N, double dt, int steps,
                               const Eigen::Vector3d& offset, bool referenceMode,
                               const std::string& discretization) {
  using Mpc = OnManifoldMpc<models::Quadrotor>;
  const models::Quadrotor model;
  Mpc::Settings s;
  s.horizon = N;
  s.dt = dt;
  s.Q = models::paperStateWeight();
  s.P = s.Q;
  s.R = models::paperInputWeight();
  s.uMin = model.inputLowerBound();
  s.uMax = model.inputUpperBound();
  s.discretization =
      discretization == "midpoint" ? Discretization::Midpoint : Discretization::Euler;
  Mpc mpc(model, s);
  const reference::QuadrotorReference ref(reference::makeTrajectory(trajectory), model);
  QuadPoint x;
  models::Quadrotor::Input u;
  ref.sample(0.0, x, u);
  x.get<"p">() += offset;
  double *U, *X, *P;
  auto Ua = newArray(steps, 4, &U);
  auto Xa = newArray(steps + 1, 10, &X);
  auto Pa = newArray(N + 1, 10, &P);
  std::vector<QuadPoint> xd(N + 1);
  std::vector<models::Quadrotor::Input> ud(N);
  quadPointTo(x, X);
  for (int i = 0; i < steps; ++i) {
    const double t = i * dt;
    const Mpc::Result* r;
    if (referenceMode) {
      r = &mpc.step(x, t, ref);
    } else {
      for (int k = 0; k <= N; ++k) {
        ref.sample(t + k * dt, xd[k], u);
        if (k < N) ud[k] = u;
      }
      r = &mpc.step(x, std::span<const QuadPoint>(xd), std::span<const Mpc::Input>(ud));
    }
    for (int c = 0; c < 4; ++c) U[4 * i + c] = r->u[c];
    if (i == steps - 1)
      for (int k = 0; k <= N; ++k) quadPointTo(r->predicted[k], P + 10 * k);
    x = model.manifold().oplus(x, dt * model.flow(x, r->u));
    quadPointTo(x, X + 10 * (i + 1));
  }
  return pyb::make_tuple(Ua, Xa, Pa);
}

}  // namespace

void bindTesting(pyb::module_& m) {
  m.def("quadrotor_closed_loop", &quadrotorClosedLoop, pyb::arg("trajectory"), pyb::arg("N"),
        pyb::arg("dt"), pyb::arg("steps"), pyb::arg("offset"), pyb::arg("reference_mode"),
        pyb::arg("discretization") = "euler");
}

}  // namespace ommpc::py
