// EXPECT: a manifold's oplusWithJacobians has the wrong signature; expected
// A manifold's fused hook with dynamic-size Jacobians: without the check the linearization
// would silently fall back to oplus, Gx and Gf.
#include <Eigen/Core>
#include <random>

#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/system/jacobians.hpp"

struct Line {
  using Point = Eigen::Matrix<double, 1, 1>;
  using Tangent = Point;
  using Flow = Point;
  using Ambient = Point;
  static constexpr int kDim = 1, kFlowDim = 1, kAmbientDim = 1;
  int dim() const { return 1; }
  int flowDim() const { return 1; }
  double chartRadius() const { return 1e300; }
  Point identity() const { return Point::Zero(); }
  Point random(std::mt19937_64&) const { return Point::Zero(); }
  Point boxplus(const Point& x, const Tangent& d, Eigen::Matrix<double, 1, 1>* J = nullptr) const {
    if (J) J->setOnes();
    return x + d;
  }
  Tangent boxminus(const Point& y, const Point& x) const { return y - x; }
  Point oplus(const Point& x, const Flow& v) const { return x + v; }
  Point oplusWithJacobians(const Point& x, const Flow& v, Eigen::MatrixXd& Gx,
                           Eigen::MatrixXd& Gf) const {
    Gx = Eigen::MatrixXd::Ones(1, 1);
    Gf = Eigen::MatrixXd::Ones(1, 1);
    return x + v;
  }
  Eigen::Matrix<double, 1, 1> Gx(const Point&, const Flow&) const { return Point::Ones(); }
  Eigen::Matrix<double, 1, 1> Gf(const Point&, const Flow&) const { return Point::Ones(); }
  Ambient ambient(const Point& x) const { return x; }
  void validate(const Point&) const {}
};

struct Cart {
  using State = ommpc::Product<ommpc::Named<"s", Line>, ommpc::Named<"v", ommpc::Rn<1>>>;
  using Input = Eigen::Matrix<double, 1, 1>;
  static constexpr int kInputDim = 1;
  State M;
  const State& manifold() const { return M; }
  State::Flow flow(const State::Point& x, const Input& u) const {
    return State::Flow(x.get<"v">()[0], u[0]);
  }
};

int main() {
  Cart s;
  ommpc::FlowJacobianX<Cart> Jx;
  ommpc::FlowJacobianU<Cart> Ju;
  ommpc::flowJacobians(s, s.M.identity(), Cart::Input::Zero(), Jx, Ju);
}
