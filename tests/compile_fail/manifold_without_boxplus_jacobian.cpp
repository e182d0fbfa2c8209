// EXPECT: m.boxplus\(x, d, J\)
// A manifold whose ⊞ has no Jacobian form: products and the linearization call
// boxplus(x, d, &J), so the Manifold concept requires it and names the missing expression.
#include <Eigen/Core>
#include <random>

#include "ommpc/manifold/concepts.hpp"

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
  Point boxplus(const Point& x, const Tangent& d) const { return x + d; }
  Tangent boxminus(const Point& y, const Point& x) const { return y - x; }
  Point oplus(const Point& x, const Flow& v) const { return x + v; }
  Eigen::Matrix<double, 1, 1> Gx(const Point&, const Flow&) const { return Point::Ones(); }
  Eigen::Matrix<double, 1, 1> Gf(const Point&, const Flow&) const { return Point::Ones(); }
  Ambient ambient(const Point& x) const { return x; }
  void validate(const Point&) const {}
};

static_assert(ommpc::Manifold<Line>);
int main() {}
