// The generic-scalar ⊞ and ⊕ (HasGenericBoxplus): with T = double they equal ⊞ and ⊕ on every
// primitive and on products, and with the AutoDiff scalar their derivative at δ = 0 is the
// ambient image of the chart's basis (checked against central differences of ⊞).
#include <gtest/gtest.h>

#include <random>
#include <unsupported/Eigen/AutoDiff>

#include "ommpc/manifold/manifold.hpp"
#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/manifold/s2.hpp"
#include "ommpc/manifold/so2.hpp"
#include "ommpc/manifold/so3.hpp"
#include "ommpc/manifold/surface.hpp"
#include "ommpc/surfaces/analytic.hpp"

namespace {

using namespace ommpc;

// The generic form flattened: a vector, a scalar angle as (cos, sin), a matrix column-major.
template <class V>
Eigen::VectorXd flat(const V& v) {
  if constexpr (std::is_arithmetic_v<V>) {
    return Eigen::Vector2d(std::cos(v), std::sin(v));
  } else {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), v.size());
  }
}

template <Manifold M>
void checkPrimitive(const M& m, int seed) {
  static_assert(HasGenericBoxplus<M>);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 0.7);
  for (int k = 0; k < 20; ++k) {
    const auto x = m.random(rng);
    typename M::Tangent d;
    typename M::Flow v;
    for (int i = 0; i < m.dim(); ++i) d[i] = g(rng);
    for (int i = 0; i < m.flowDim(); ++i) v[i] = g(rng);
    // (a surface's generic form is its (x, y): the head of its ambient (x, y, z))
    const Eigen::VectorXd yb = flat(m.template boxplusT<double>(x, d));
    const Eigen::VectorXd yo = flat(m.template oplusT<double>(x, v));
    EXPECT_LT((yb - m.ambient(m.boxplus(x, d)).head(yb.size())).norm(), 1e-12)
        << "boxplusT, sample " << k;
    EXPECT_LT((yo - m.ambient(m.oplus(x, v)).head(yo.size())).norm(), 1e-12)
        << "oplusT, sample " << k;
    // d/dδ of the generic ⊞ at δ = 0 by automatic differentiation vs central differences.
    using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, M::kDim, 1>>;
    Eigen::Matrix<AD, M::kDim, 1> da;
    for (int i = 0; i < M::kDim; ++i) da[i] = AD(0.0, Eigen::Matrix<double, M::kDim, 1>::Unit(i));
    const auto ya = m.template boxplusT<AD>(x, da);
    for (int i = 0; i < M::kDim; ++i) {
      typename M::Tangent e = M::Tangent::Zero();
      e[i] = 1e-6;
      const Eigen::VectorXd fd =
          (m.ambient(m.boxplus(x, e)) - m.ambient(m.boxplus(x, (-e).eval()))) / 2e-6;
      Eigen::VectorXd ad(yb.size());
      if constexpr (std::is_same_v<std::remove_cvref_t<decltype(ya)>, AD>) {
        ad << -std::sin(ya.value()) * ya.derivatives()[i],
            std::cos(ya.value()) * ya.derivatives()[i];
      } else {
        for (Eigen::Index r = 0; r < ad.size(); ++r) ad[r] = ya.data()[r].derivatives()[i];
      }
      EXPECT_LT((ad - fd.head(ad.size())).norm(), 1e-8) << "derivative " << i << ", sample " << k;
    }
  }
}

TEST(GenericBoxplus, EveryPrimitive) {
  checkPrimitive(R3{}, 1);
  checkPrimitive(SO2{}, 2);
  checkPrimitive(SO3{}, 3);
  checkPrimitive(S2{}, 4);
  // (a domain wide enough that x ⊞ δ of a random point stays inside)
  const Eigen::AlignedBox2d box(Eigen::Vector2d(-50, -50), Eigen::Vector2d(50, 50));
  checkPrimitive(Surface(makeHillsSurface(1.0, 4.0, 3.0, box)), 5);
}

TEST(GenericBoxplus, ProductIsATupleOfComponents) {
  using M = Product<Named<"q", S2>, Named<"w", R3>, Named<"R", SO3>, Named<"a", SO2>>;
  static_assert(HasGenericBoxplus<M>);
  const M m;
  std::mt19937_64 rng(6);
  const auto x = m.random(rng);
  Eigen::Matrix<double, 9, 1> d;
  d << 0.3, -0.2, 1, 2, 3, 0.1, 0.2, -0.4, 2.5;
  const auto y = m.boxplus(x, d);
  const auto [q, w, R, a] = m.boxplusT<double>(x, d);
  EXPECT_LT((q - y.get<"q">().vector()).norm(), 1e-12);
  EXPECT_LT((w - y.get<"w">()).norm(), 1e-12);
  EXPECT_LT((R - y.get<"R">().matrix()).norm(), 1e-12);
  EXPECT_NEAR(std::remainder(a - y.get<"a">().radians(), 2 * M_PI), 0.0, 1e-12);
  Eigen::Matrix<double, 10, 1> v;
  v << 0.3, -0.2, 0.5, 1, 2, 3, 0.1, 0.2, -0.4, 2.5;
  const auto z = m.oplus(x, v);
  const auto [q2, w2, R2, a2] = m.oplusT<double>(x, v);
  EXPECT_LT((q2 - z.get<"q">().vector()).norm(), 1e-12);
  EXPECT_LT((w2 - z.get<"w">()).norm(), 1e-12);
  EXPECT_LT((R2 - z.get<"R">().matrix()).norm(), 1e-12);
  EXPECT_NEAR(std::remainder(a2 - z.get<"a">().radians(), 2 * M_PI), 0.0, 1e-12);
}

}  // namespace
