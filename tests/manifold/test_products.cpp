// The generic manifold suite on products, and product-specific behaviour.
#include "manifold/cases.hpp"

namespace ommpc::testing {

using QuadState = Product<Named<"p", R3>, Named<"v", R3>, Named<"R", SO3>>;
using UgvState = Product<Named<"p", Surface>, Named<"yaw", SO2>>;
using Pendulum = Product<Named<"q", S2>, Named<"w", R3>>;
using Mixed = Product<RX, SO3, S2, SO2>;

template <class M>
auto rotationShell(const M& m, std::mt19937_64& rng) {
  return shellTangents(m, rng, kPi - 1e-4, 100);
}

struct QuadCase {
  using M = QuadState;
  static M make() { return M(); }
  static auto boundary(const M& m, std::mt19937_64& rng) { return rotationShell(m, rng); }
  static constexpr double kBoundaryTol = 1e-10;
};

struct UgvCase {
  using M = UgvState;
  static M make() { return M(Surface(steepSurface()), SO2()); }
  // Steps to the surface's edge combined with yaw steps of nearly ±π.
  static auto boundary(const M& m, std::mt19937_64& rng) {
    std::vector<std::pair<M::Point, M::Tangent>> out;
    int i = 0;
    for (const auto& [p, dp] : surfaceEdge(m.component<"p">(), rng)) {
      M::Point x = m.random(rng);
      x.get<"p">() = p;
      M::Tangent d;
      d << dp, (i++ % 2 ? 1.0 : -1.0) * (kPi - 1e-9);
      out.emplace_back(x, d);
    }
    return out;
  }
  static constexpr double kBoundaryTol = 1e-12;
};

struct PendulumCase {
  using M = Pendulum;
  static M make() { return M(); }
  static auto boundary(const M& m, std::mt19937_64& rng) { return rotationShell(m, rng); }
  static constexpr double kBoundaryTol = 1e-10;
};

struct MixedCase {
  using M = Mixed;
  static M make() { return M(RX(4), SO3(), S2(), SO2()); }
  static auto boundary(const M& m, std::mt19937_64& rng) { return rotationShell(m, rng); }
  static constexpr double kBoundaryTol = 1e-10;
};

using Products = ::testing::Types<QuadCase, UgvCase, PendulumCase, MixedCase>;
INSTANTIATE_TYPED_TEST_SUITE_P(Product, ManifoldSuite, Products);

TEST(Product, DimensionsAndOffsetsAreStatic) {
  static_assert(QuadState::kDim == 9 && QuadState::kFlowDim == 9);
  static_assert(UgvState::kDim == 3 && UgvState::kFlowDim == 3);
  static_assert(Pendulum::kDim == 5 && Pendulum::kFlowDim == 6);
  static_assert(Mixed::kDim == Eigen::Dynamic);
  static_assert(QuadState::indexOf<"R">() == 2 && UgvState::indexOf<"yaw">() == 1);
  const QuadState m;
  EXPECT_EQ(m.tangentOffset<2>(), 6);
  const Pendulum pm;
  EXPECT_EQ(pm.tangentOffset<1>(), 2);
  EXPECT_EQ(pm.flowOffset<1>(), 3);
  const Mixed mm(RX(4), SO3(), S2(), SO2());
  EXPECT_EQ(mm.dim(), 4 + 3 + 2 + 1);
  EXPECT_EQ(mm.flowDim(), 4 + 3 + 3 + 1);
}

TEST(Product, ComponentsReachableByNameAndIndex) {
  const QuadState m;
  QuadState::Point x = m.identity();
  x.get<"p">() = Eigen::Vector3d(1, 2, 3);
  x.get<"R">() = Rotation::exp(Eigen::Vector3d(0.1, -0.2, 0.3));
  EXPECT_EQ(x.get<0>(), Eigen::Vector3d(1, 2, 3));
  QuadState::Tangent d = QuadState::Tangent::Zero();
  m.segment<"R">(d) = Eigen::Vector3d(0.4, 0.5, 0.6);
  m.segment<"v">(d) = Eigen::Vector3d(7, 8, 9);
  EXPECT_EQ(d.segment<3>(6), Eigen::Vector3d(0.4, 0.5, 0.6));
  EXPECT_EQ(d.segment<3>(3), Eigen::Vector3d(7, 8, 9));
  const QuadState::Point y = m.boxplus(x, d);
  EXPECT_LT((y.get<"v">() - Eigen::Vector3d(7, 8, 9)).norm(), 1e-15);
  EXPECT_LT(
      (m.component<"R">().boxminus(y.get<"R">(), x.get<"R">()) - Eigen::Vector3d(0.4, 0.5, 0.6))
          .norm(),
      1e-14);
}

TEST(Product, JacobiansAreBlockDiagonalOfComponents) {
  const QuadState m;
  std::mt19937_64 rng(7);
  const auto x = m.random(rng);
  const QuadState::Flow v = QuadState::Flow::Random();
  const auto Gx = m.Gx(x, v);
  const auto Gf = m.Gf(x, v);
  EXPECT_TRUE((Gx.block<6, 6>(0, 0).isIdentity(0.0)));
  EXPECT_TRUE((Gx.block<6, 3>(0, 6).isZero(0.0)));
  EXPECT_TRUE((Gx.block<3, 6>(6, 0).isZero(0.0)));
  EXPECT_TRUE((Gf.block<6, 3>(0, 6).isZero(0.0)));
  EXPECT_TRUE((Gf.block<6, 6>(0, 0).isIdentity(0.0)));
  EXPECT_LT((Gx.block<3, 3>(6, 6) - so3::expMatrix(-v.tail<3>())).norm(), 1e-15);
  EXPECT_LT((Gf.block<3, 3>(6, 6) - so3::rightJacobian(v.tail<3>())).norm(), 1e-15);
}

TEST(Product, ValidationReachesComponents) {
  const UgvState m{Surface(steepSurface()), SO2()};
  UgvState::Point x = m.identity();
  x.get<"p">() = SurfacePoint::fromPositionUnchecked(Eigen::Vector3d(0.5, 0.5, 100.0));
  EXPECT_THROW(m.validate(x), NotOnManifoldError);
  UgvState::Tangent d(10.0, 0.0, 0.0);  // leaves the domain [-4, 4]²
  EXPECT_THROW((void)m.boxplus(m.identity(), d), DomainError);
}

}  // namespace ommpc::testing
