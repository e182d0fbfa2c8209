// EXPECT: flowLocal cannot be called with the automatic-differentiation scalar
// flowLocal with a double input: it compiles for T = double, and without the check fails deep
// inside Eigen once automatic differentiation instantiates it.
#include "ommpc/manifold/rn.hpp"
#include "ommpc/system/jacobians.hpp"

struct Damped {
  using State = ommpc::R3;
  using Input = Eigen::Vector3d;
  static constexpr int kInputDim = 3;
  State M;
  const State& manifold() const { return M; }
  State::Flow flow(const State::Point& x, const Input& u) const { return u - x; }
  template <class T>
  Eigen::Matrix<T, 3, 1> flowLocal(const State::Point& x, const Eigen::Matrix<T, 3, 1>& dx,
                                   const Input& u) const {
    return u.cast<T>() - (x.cast<T>() + dx);
  }
};

int main() {
  Damped s;
  ommpc::FlowJacobianX<Damped> Jx;
  ommpc::FlowJacobianU<Damped> Ju;
  ommpc::flowJacobians(s, s.M.identity(), Damped::Input::Zero(), Jx, Ju);
}
