// EXPECT: flowAndJacobians has the wrong signature; expected
// The fused hook with its arguments in another order.
#include "ommpc/manifold/rn.hpp"
#include "ommpc/system/jacobians.hpp"

struct Integrator {
  using State = ommpc::R3;
  using Input = Eigen::Vector3d;
  static constexpr int kInputDim = 3;
  State M;
  const State& manifold() const { return M; }
  State::Flow flow(const State::Point&, const Input& u) const { return u; }
  void flowAndJacobians(const State::Point&, const Input& u, Eigen::Matrix3d& Jx,
                        Eigen::Matrix3d& Ju, State::Flow& f) const {
    f = u;
    Jx.setZero();
    Ju.setIdentity();
  }
};

int main() {
  Integrator s;
  ommpc::FlowJacobianX<Integrator> Jx;
  ommpc::FlowJacobianU<Integrator> Ju;
  ommpc::flowJacobians(s, s.M.identity(), Integrator::Input::Zero(), Jx, Ju);
}
