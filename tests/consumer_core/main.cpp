// ommpc::core alone: MPC steps (each a structured QP solve) of the library's quadrotor and
// pendulum, compiled with -march=native under AddressSanitizer against the library's default
// build (see CMakeLists.txt).
#include <cstdio>
#include <ommpc/models/instances.hpp>
#include <vector>

int main() {
  using namespace ommpc;
  int failures = 0;
  {
    const models::Quadrotor quad;
    OnManifoldMpc<models::Quadrotor>::Settings s;
    s.uMin = quad.inputLowerBound();
    s.uMax = quad.inputUpperBound();
    OnManifoldMpc<models::Quadrotor> mpc(quad, s);
    const auto hover = quad.manifold().identity();
    const std::vector<models::Quadrotor::Point> xd(9, hover);
    const std::vector<models::Quadrotor::Input> ud(8, quad.hoverInput());
    const auto& r = mpc.step(hover, xd, ud);
    const double err = (r.u - quad.hoverInput()).norm();
    std::printf("quadrotor: %s, |u - u_hover| = %.3e\n", qp::toString(r.status), err);
    failures += !(r.status == qp::Status::Solved && err < 1e-9);
  }
  {
    const models::Pendulum pend(9.81);
    OnManifoldMpc<models::Pendulum>::Settings s;
    s.horizon = 20;
    s.uMin = Eigen::Vector3d::Constant(-30);
    s.uMax = Eigen::Vector3d::Constant(30);
    OnManifoldMpc<models::Pendulum> mpc(pend, s);
    const auto x0 = pend.makeState(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero());
    const auto xd = pend.makeState(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero());
    const auto& r =
        mpc.step(x0, 0.0, [&](double, models::Pendulum::Point& x, models::Pendulum::Input& u) {
          x = xd;
          u = pend.inputFor(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero());
        });
    std::printf("pendulum: %s, u = (%.3f, %.3f, %.3f), %d predicted states\n",
                qp::toString(r.status), r.u[0], r.u[1], r.u[2], int(r.predicted.size()));
    failures += !(r.status == qp::Status::Solved && r.u.allFinite() && r.predicted.size() == 21);
  }
  return failures;
}
