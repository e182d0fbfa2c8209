// EXPECT: flowJacobians has the wrong signature; expected
// Jacobians with the input Jacobian as a dynamic matrix: without the check the hook would be
// silently ignored (numeric Jacobians instead of the analytic ones).
#include "ommpc/manifold/rn.hpp"
#include "ommpc/system/jacobians.hpp"

struct Integrator {
  using State = ommpc::R3;
  using Input = Eigen::Vector3d;
  static constexpr int kInputDim = 3;
  State M;
  const State& manifold() const { return M; }
  State::Flow flow(const State::Point&, const Input& u) const { return u; }
  void flowJacobians(const State::Point&, const Input&, Eigen::Matrix3d& Jx,
                     Eigen::MatrixXd& Ju) const {
    Jx.setZero();
    Ju = Eigen::MatrixXd::Identity(3, 3);
  }
};

int main() {
  Integrator s;
  ommpc::FlowJacobianX<Integrator> Jx;
  ommpc::FlowJacobianU<Integrator> Ju;
  ommpc::flowJacobians(s, s.M.identity(), Integrator::Input::Zero(), Jx, Ju);
}
