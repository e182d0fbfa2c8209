// Surface specifics: the chart lives in the X–Y plane, the domain is respected, points off the
// surface are rejected, and derivatives given by built-in surfaces are consistent.
#include <gtest/gtest.h>

#include "manifold/cases.hpp"

namespace ommpc::testing {
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ManifoldSuite);
namespace {

TEST(Surface, BoxplusLiftsOntoTheSurface) {
  const Surface s(steepSurface());
  std::mt19937_64 rng(9);
  for (int i = 0; i < 200; ++i) {
    const auto x = s.random(rng);
    const Eigen::Vector2d d = 0.5 * (s.random(rng).xy() - x.xy());
    const auto y = s.boxplus(x, d);
    EXPECT_LT((y.xy() - (x.xy() + d)).norm(), 1e-14);
    EXPECT_NEAR(y.z(), s.function().height(y.xy()), 1e-14);
  }
}

TEST(Surface, OutsideTheDomainIsAClearError) {
  const Surface s(makeHillsSurface(1.0, 5.0, 5.0, box(-10.0, 10.0)));
  EXPECT_THROW(s.point(Eigen::Vector2d(10.5, 0.0)), DomainError);
  EXPECT_THROW((void)s.boxplus(s.point(Eigen::Vector2d(9.0, 0.0)), Eigen::Vector2d(2.0, 0.0)),
               DomainError);
  EXPECT_THROW((void)s.oplus(s.point(Eigen::Vector2d(0.0, -9.5)), Eigen::Vector2d(0.0, -1.0)),
               DomainError);
  EXPECT_NO_THROW(s.point(Eigen::Vector2d(10.0, -10.0)));  // the boundary belongs to the box
  try {
    s.point(Eigen::Vector2d(10.5, 0.0));
    FAIL() << "no exception";
  } catch (const DomainError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("outside the domain"), std::string::npos) << msg;
    EXPECT_NE(msg.find("hills"), std::string::npos) << msg;
  }
  EXPECT_THROW(s.point(Eigen::Vector2d(std::nan(""), 0.0)), NonFiniteError);
}

TEST(Surface, PointsOffTheSurfaceAreRejected) {
  const Surface s(steepSurface());
  const auto p = s.point(Eigen::Vector2d(0.3, -0.2));
  EXPECT_NO_THROW(s.validate(p));
  EXPECT_THROW(
      s.validate(SurfacePoint::fromPositionUnchecked(p.position() + Eigen::Vector3d(0, 0, 0.01))),
      NotOnManifoldError);
  EXPECT_THROW(s.validate(SurfacePoint::fromPositionUnchecked(Eigen::Vector3d(5.0, 0.0, 0.0))),
               DomainError);
}

// The gradient and Hessian a surface reports must be the derivatives of its height.
void expectConsistentDerivatives(const SurfaceFunction& f, std::mt19937_64& rng) {
  const Surface s(std::shared_ptr<const SurfaceFunction>(&f, [](const SurfaceFunction*) {}));
  const double h = 1e-5;
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector2d p = s.random(rng).xy();
    const Eigen::AlignedBox2d b = f.domainBox();
    p = p.cwiseMax(b.min() + Eigen::Vector2d::Constant(2 * h))
            .cwiseMin(b.max() - Eigen::Vector2d::Constant(2 * h));
    const SurfaceLocal L = f.evaluate(p);
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector2d e = h * Eigen::Vector2d::Unit(j);
      EXPECT_NEAR(L.gradient[j], (f.height(p + e) - f.height(p - e)) / (2 * h), 1e-6);
      const Eigen::Vector2d dg =
          (f.evaluate(p + e).gradient - f.evaluate(p - e).gradient) / (2 * h);
      EXPECT_LT((L.hessian.col(j) - dg).norm(), 1e-6);
    }
    EXPECT_LT((L.hessian - L.hessian.transpose()).norm(), 1e-12);
  }
}

TEST(Surface, BuiltInDerivativesAreConsistent) {
  std::mt19937_64 rng(10);
  expectConsistentDerivatives(*makeHillsSurface(2.0, 7.0, 11.0, box(-30, 30)), rng);
  expectConsistentDerivatives(*makePlaneSurface(1.0, 0.3, -0.2, box(-5, 5)), rng);
  expectConsistentDerivatives(*steepSurface(), rng);
}

TEST(Surface, MalformedDefinitionsAreConfigErrors) {
  EXPECT_THROW(FunctionSurface(nullptr, nullptr, nullptr), ConfigError);
  EXPECT_THROW(makeHillsSurface(1.0, 0.0, 1.0, box(-1, 1)), ConfigError);
  EXPECT_THROW(Surface(std::shared_ptr<const SurfaceFunction>()), ConfigError);
}

}  // namespace
}  // namespace ommpc::testing
