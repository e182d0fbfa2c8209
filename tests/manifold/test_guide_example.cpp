// The worked example of docs/adding-a-manifold.md, compiled and run through the generic suite:
// positive reals with a logarithmic chart and an additive flow.
#include <cmath>

#include "manifold/manifold_suite.hpp"

namespace ommpc::testing {

struct PositiveReal {
  using Point = double;
  static constexpr int kDim = 1, kFlowDim = 1, kAmbientDim = 1;
  using Tangent = Eigen::Matrix<double, 1, 1>;
  using Flow = Eigen::Matrix<double, 1, 1>;
  using Ambient = Eigen::Matrix<double, 1, 1>;
  static constexpr double kChartRadius = std::numeric_limits<double>::infinity();

  int dim() const { return 1; }
  int flowDim() const { return 1; }
  double chartRadius() const { return kChartRadius; }
  Point identity() const { return 1.0; }
  template <class Rng>
  Point random(Rng& rng) const {
    return std::exp(std::normal_distribution<double>(0.0, 1.0)(rng));
  }
  // x ⊞ δ = x e^δ, y ⊟ x = log(y / x)
  Point boxplus(const Point& x, const Tangent& d, Eigen::Matrix<double, 1, 1>* J = nullptr) const {
    detail::requireFinite(d, "PositiveReal::boxplus: delta");
    if (J) J->setOnes();
    return x * std::exp(d[0]);
  }
  Tangent boxminus(const Point& y, const Point& x) const { return Tangent(std::log(y / x)); }
  // x ⊕ v = x + v (must stay positive)
  Point oplus(const Point& x, const Flow& v) const {
    detail::requireFinite(v, "PositiveReal::oplus: v");
    if (!(x + v[0] > 0.0)) throw DomainError("PositiveReal::oplus: x + v is not positive");
    return x + v[0];
  }
  // G_x = ∂/∂δ log((x e^δ + v) / (x + v)) = x / (x + v);  G_f = ∂/∂δ log((x + v + δ)/(x + v)) =
  // 1/(x + v)
  Eigen::Matrix<double, 1, 1> Gx(const Point& x, const Flow& v) const {
    return Eigen::Matrix<double, 1, 1>(x / (x + v[0]));
  }
  Eigen::Matrix<double, 1, 1> Gf(const Point& x, const Flow& v) const {
    return Eigen::Matrix<double, 1, 1>(1.0 / (x + v[0]));
  }
  Ambient ambient(const Point& x) const { return Ambient(x); }
  void validate(const Point& x) const {
    if (!std::isfinite(x)) throw NonFiniteError("PositiveReal: not finite");
    if (!(x > 0.0)) throw NotOnManifoldError("PositiveReal: not positive");
  }
};
static_assert(Manifold<PositiveReal>);

struct PositiveRealCase {
  using M = PositiveReal;
  static M make() { return M(); }
  static auto boundary(const M& m, std::mt19937_64& rng) { return shellTangents(m, rng, 20.0, 50); }
  static constexpr double kBoundaryTol = 1e-12;
};

// In a product with a rotation, e.g. a spinning body with an uncertain scale.
struct ScaledRotationCase {
  using M = Product<Named<"scale", PositiveReal>, Named<"R", SO3>>;
  static M make() { return M(); }
  static auto boundary(const M& m, std::mt19937_64& rng) {
    return shellTangents(m, rng, 3.14159265358979 - 1e-4, 50);
  }
  static constexpr double kBoundaryTol = 1e-10;
};

using GuideCases = ::testing::Types<PositiveRealCase, ScaledRotationCase>;
INSTANTIATE_TYPED_TEST_SUITE_P(GuideExample, ManifoldSuite, GuideCases);

}  // namespace ommpc::testing
