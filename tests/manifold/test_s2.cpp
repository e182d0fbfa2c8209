// S² specifics: the tangent basis everywhere (poles included), drift-free flows, bad input,
// and the pendulum flow of the paper.
#include <gtest/gtest.h>

#include <numbers>
#include <ommpc/manifold/numeric.hpp>
#include <ommpc/manifold/s2.hpp>
#include <random>

namespace ommpc {
namespace {

void expectRightHandedBasis(const Eigen::Vector3d& x) {
  const S2::Basis B = S2::tangentBasis(x);
  ASSERT_TRUE(B.allFinite());
  EXPECT_LT((B.transpose() * B - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((B.transpose() * x).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((B.col(0).cross(B.col(1)) - x).norm(), 1e-14);
}

TEST(S2, TangentBasisIsOrthonormalEverywhereIncludingPoles) {
  for (const Eigen::Vector3d& x :
       {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(1, 0, 0),
        Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(1e-9, 0, -1).normalized(),
        Eigen::Vector3d(0, 1e-9, 1).normalized(), Eigen::Vector3d(1, 1, 1e-17).normalized(),
        Eigen::Vector3d(1, 1, -1e-17).normalized()}) {
    SCOPED_TRACE(::testing::Message() << x.transpose());
    expectRightHandedBasis(x);
  }
  std::mt19937_64 rng(5);
  const S2 m;
  for (int i = 0; i < 1000; ++i) expectRightHandedBasis(m.random(rng).vector());
}

TEST(S2, JacobiansAtBothPolesAndAcrossTheBasisSwitch) {
  const S2 m;
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n(0.0, 0.3);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, -1),
                                   Eigen::Vector3d(1, 0, 1e-12).normalized()}) {
    const UnitVector3 x = UnitVector3::fromVector(p);
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d v(n(rng), n(rng), n(rng));
      EXPECT_LT((m.Gx(x, v) - numeric::Gx(m, x, v)).cwiseAbs().maxCoeff(), 1e-6);
      EXPECT_LT((m.Gf(x, v) - numeric::Gf(m, x, v)).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
}

TEST(S2, GeodesicDistanceIsChartNorm) {
  const S2 m;
  std::mt19937_64 rng(7);
  for (int i = 0; i < 500; ++i) {
    const UnitVector3 x = m.random(rng), y = m.random(rng);
    const double angle = std::acos(std::clamp(x.vector().dot(y.vector()), -1.0, 1.0));
    EXPECT_NEAR(m.boxminus(y, x).norm(), angle, 1e-7);
  }
}

TEST(S2, PendulumFlowIsRotationOfThePoint) {
  // q ⊕ Δt ω = Exp(Δt ω) q (paper Sec. III-A); an axis through q leaves it fixed.
  const S2 m;
  const UnitVector3 q = UnitVector3::fromDirection(Eigen::Vector3d(1, 2, 3));
  EXPECT_LT((m.oplus(q, 0.7 * q.vector()).vector() - q.vector()).norm(), 1e-15);
  const Eigen::Vector3d w(0.0, 0.0, std::numbers::pi / 2);
  const UnitVector3 e1 = UnitVector3::fromVector(Eigen::Vector3d::UnitX());
  EXPECT_LT((m.oplus(e1, w).vector() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

TEST(S2, FlowStaysUnitForAMillionSteps) {
  const S2 m;
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n(0.0, 0.5);
  UnitVector3 q = m.random(rng);
  for (int i = 0; i < 1000000; ++i) q = m.oplus(q, Eigen::Vector3d(n(rng), n(rng), n(rng)));
  EXPECT_NEAR(q.vector().norm(), 1.0, 1e-12);
}

TEST(S2, BadInputIsRejectedWithClearErrors) {
  EXPECT_THROW(UnitVector3::fromVector(Eigen::Vector3d::Zero()), NotOnManifoldError);
  EXPECT_THROW(UnitVector3::fromDirection(Eigen::Vector3d::Zero()), NotOnManifoldError);
  EXPECT_THROW(UnitVector3::fromVector(Eigen::Vector3d(2, 0, 0)), NotOnManifoldError);
  EXPECT_THROW(UnitVector3::fromVector(Eigen::Vector3d(std::nan(""), 0, 1)), NonFiniteError);
  try {
    UnitVector3::fromVector(Eigen::Vector3d::Zero());
    FAIL() << "no exception";
  } catch (const NotOnManifoldError& e) {
    EXPECT_NE(std::string(e.what()).find("zero vector"), std::string::npos) << e.what();
  }
  EXPECT_NEAR(UnitVector3::fromDirection(Eigen::Vector3d(0, 0, -5)).vector().z(), -1.0, 1e-15);
}

}  // namespace
}  // namespace ommpc
