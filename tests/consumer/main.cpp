// A downstream project: uses the installed ommpc package through find_package — the README's
// example: a quadrotor MPC step at hover.
#include <cstdio>
#include <ommpc/ommpc.hpp>
#include <vector>

int main() {
  using namespace ommpc;
  models::Quadrotor quad;
  OnManifoldMpc<models::Quadrotor>::Settings s;
  s.horizon = 8;
  s.dt = 0.01;
  s.Q = models::paperStateWeight();
  s.P = s.Q;
  s.R = models::paperInputWeight();
  s.uMin = quad.inputLowerBound();
  s.uMax = quad.inputUpperBound();
  OnManifoldMpc<models::Quadrotor> mpc(quad, s);
  const auto hover = quad.manifold().identity();
  const std::vector<models::Quadrotor::Point> xd(9, hover);
  const std::vector<models::Quadrotor::Input> ud(8, quad.hoverInput());
  const auto& r = mpc.step(hover, xd, ud);
  const double err = (r.u - quad.hoverInput()).norm();
  std::printf("consumer: status %s, |u - u_hover| = %.3e\n", qp::toString(r.status), err);
  return r.status == qp::Status::Solved && err < 1e-9 ? 0 : 1;
}
