// Analytic surfaces: every reported gradient and Hessian is the derivative of the height
// (central differences at random points), the registry is complete, the domains are what the
// vehicle needs, and malformed parameters are ConfigErrors naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "ommpc/manifold/surface.hpp"
#include "ommpc/surfaces/analytic.hpp"

namespace ommpc::surfaces {
namespace {

Eigen::Vector2d randomInside(const SurfaceFunction& f, std::mt19937_64& rng, double margin) {
  const Eigen::AlignedBox2d b = f.domainBox();
  std::uniform_real_distribution<double> ux(b.min().x() + margin, b.max().x() - margin);
  std::uniform_real_distribution<double> uy(b.min().y() + margin, b.max().y() - margin);
  return Eigen::Vector2d(ux(rng), uy(rng));
}

// ∇F from differences of F, ∇²F from differences of ∇F and from second differences of F.
void expectDerivativesMatchDifferences(const SurfaceFunction& f, std::mt19937_64& rng) {
  const double h = 1e-4;
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector2d p = randomInside(f, rng, 2 * h);
    const SurfaceLocal L = f.evaluate(p);
    EXPECT_DOUBLE_EQ(L.height, f.height(p)) << f.name();
    const double scale = 1.0 + std::abs(L.height);
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector2d e = h * Eigen::Vector2d::Unit(j);
      const double fd = (f.height(p + e) - f.height(p - e)) / (2 * h);
      EXPECT_NEAR(L.gradient[j], fd, 1e-7 * scale) << f.name() << " at " << p.transpose();
      const Eigen::Vector2d dg =
          (f.evaluate(p + e).gradient - f.evaluate(p - e).gradient) / (2 * h);
      EXPECT_LT((L.hessian.col(j) - dg).norm(), 1e-7 * scale) << f.name();
      const double d2 = (f.height(p + e) - 2 * f.height(p) + f.height(p - e)) / (h * h);
      EXPECT_NEAR(L.hessian(j, j), d2, 1e-4 * scale) << f.name();
    }
    EXPECT_EQ(L.hessian(0, 1), L.hessian(1, 0)) << f.name();
    EXPECT_TRUE(L.gradient.allFinite() && L.hessian.allFinite());
  }
}

TEST(AnalyticSurfaces, RegistryListsAndBuildsEverySurface) {
  const std::vector<std::string> names = analyticSurfaceNames();
  EXPECT_EQ(names, (std::vector<std::string>{"plane", "slope", "hills", "saddle", "road"}));
  for (const std::string& n : names) {
    const auto f = makeAnalyticSurface(n);
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(f->name(), n);
    const Eigen::AlignedBox2d b = f->domainBox();
    EXPECT_TRUE(b.min().allFinite() && b.max().allFinite()) << n;
    EXPECT_GT(b.volume(), 0.0) << n;
    EXPECT_TRUE(f->contains(b.center()));
  }
}

TEST(AnalyticSurfaces, UnknownNameListsTheValidOnes) {
  try {
    (void)makeAnalyticSurface("moon");
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("moon"), std::string::npos) << msg;
    for (const std::string& n : analyticSurfaceNames()) {
      EXPECT_NE(msg.find(n), std::string::npos) << msg;
    }
  }
}

TEST(AnalyticSurfaces, DerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(41);
  for (const std::string& n : analyticSurfaceNames()) {
    expectDerivativesMatchDifferences(*makeAnalyticSurface(n), rng);
  }
  // Non-default parameters too (oblique slope, anisotropic hills, tight saddle, phased road).
  SlopeParams sp = SlopeParams::fromPercent(25.0, 2.2);
  sp.height = -3.0;
  expectDerivativesMatchDifferences(SlopeSurface(sp), rng);
  HillsParams hp;
  hp.amplitude = 2.5;
  hp.wavelength_x = 7.0;
  hp.wavelength_y = 13.0;
  expectDerivativesMatchDifferences(HillsSurface(hp), rng);
  SaddleParams sa;
  sa.radius = 3.0;
  expectDerivativesMatchDifferences(SaddleSurface(sa), rng);
  RoadParams rp;
  rp.rolling_phase = 1.1;
  rp.bank = -0.08;
  rp.bank_wavelength = 31.0;
  expectDerivativesMatchDifferences(RoadSurface(rp), rng);
}

TEST(AnalyticSurfaces, ShapesAreTheDocumentedOnes) {
  std::mt19937_64 rng(42);
  const PlaneSurface plane(PlaneParams{2.5});
  const SlopeSurface slope(SlopeParams::fromAngle(std::atan(0.2), std::numbers::pi / 2));
  EXPECT_NEAR(slope.params().grade, 0.2, 1e-15);
  EXPECT_NEAR(SlopeParams::fromPercent(12.0).grade, 0.12, 1e-15);
  SaddleParams sap;
  sap.radius = 5.0;
  const SaddleSurface saddle(sap);
  const HillsSurface hills;  // same formula as the core's makeHillsSurface
  const auto coreHills = makeHillsSurface(1.0, 20.0, 20.0, hills.domainBox());
  for (int n = 0; n < 100; ++n) {
    const Eigen::Vector2d p = randomInside(hills, rng, 0.0);
    EXPECT_EQ(plane.height(p), 2.5);
    EXPECT_EQ(plane.evaluate(p).gradient, Eigen::Vector2d::Zero());
    // The slope rises along +y (azimuth π/2) with grade 0.2.
    EXPECT_NEAR(slope.height(p + Eigen::Vector2d(0.0, 1.0)) - slope.height(p), 0.2, 1e-12);
    EXPECT_NEAR(slope.height(p + Eigen::Vector2d(1.0, 0.0)) - slope.height(p), 0.0, 1e-12);
    const Eigen::Vector2d q = randomInside(saddle, rng, 0.0);
    EXPECT_NEAR(saddle.height(q), (q.x() * q.x() - q.y() * q.y()) / 10.0, 1e-12);
    EXPECT_LT((saddle.evaluate(q).hessian - Eigen::Vector2d(0.2, -0.2).asDiagonal().toDenseMatrix())
                  .norm(),
              1e-15);
    const SurfaceLocal a = hills.evaluate(p), b = coreHills->evaluate(p);
    EXPECT_NEAR(a.height, b.height, 1e-12);
    EXPECT_LT((a.gradient - b.gradient).norm(), 1e-12);
    EXPECT_LT((a.hessian - b.hessian).norm(), 1e-12);
  }
}

TEST(AnalyticSurfaces, RoadIsLargeHillyAndDrivable) {
  const auto road = makeAnalyticSurface("road");
  const Eigen::AlignedBox2d b = road->domainBox();
  EXPECT_GE(b.sizes().x(), 80.0);
  EXPECT_GE(b.sizes().y(), 80.0);
  // A 100 m loop: a circle of radius 16 m centred in the domain fits with margin.
  EXPECT_TRUE(b.contains(Eigen::AlignedBox2d(Eigen::Vector2d(-20, -20), Eigen::Vector2d(20, 20))));
  double zmin = 1e9, zmax = -1e9, grade = 0.0, bankMax = 0.0;
  for (int i = 0; i <= 80; ++i) {
    for (int j = 0; j <= 80; ++j) {
      const Eigen::Vector2d p = b.min() + Eigen::Vector2d(i, j).cwiseProduct(b.sizes()) / 80.0;
      const SurfaceLocal L = road->evaluate(p);
      zmin = std::min(zmin, L.height);
      zmax = std::max(zmax, L.height);
      grade = std::max(grade, L.gradient.norm());
      bankMax = std::max(bankMax, std::abs(L.gradient.y()));
    }
  }
  EXPECT_GT(zmax - zmin, 5.0);  // several metres of relief
  EXPECT_LT(grade, 0.35);       // but drivable
  EXPECT_GT(grade, 0.1);
  EXPECT_GT(bankMax, 0.05);  // a cross-slope along y
  // It works as the manifold of the vehicle: points inside lift, points outside are refused.
  const Surface S(road);
  EXPECT_NEAR(S.point(Eigen::Vector2d(3.0, -7.0)).z(), road->height(Eigen::Vector2d(3.0, -7.0)),
              1e-15);
  EXPECT_THROW(S.point(Eigen::Vector2d(41.0, 0.0)), DomainError);
}

template <class Fn>
void expectConfigError(Fn&& fn, const std::string& needle) {
  try {
    fn();
    ADD_FAILURE() << "no ConfigError (expected one mentioning '" << needle << "')";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(AnalyticSurfaces, MalformedParametersAreConfigErrors) {
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  expectConfigError([&] { PlaneSurface(PlaneParams{nan}); }, "height");
  expectConfigError([] { PlaneSurface(PlaneParams{0.0, Eigen::AlignedBox2d()}); }, "domain");
  expectConfigError([&] { PlaneSurface(PlaneParams{0.0, squareBox(-inf, inf)}); }, "finite");
  expectConfigError([] { (void)SlopeParams::fromAngle(std::numbers::pi / 2); }, "angle");
  expectConfigError([] { (void)SlopeParams::fromAngle(-0.1); }, "angle");
  expectConfigError([] { (void)SlopeParams::fromPercent(-5.0); }, "grade");
  expectConfigError(
      [&] {
        SlopeParams p;
        p.azimuth = nan;
        SlopeSurface s(p);
      },
      "azimuth");
  expectConfigError(
      [] {
        HillsParams p;
        p.wavelength_y = 0.0;
        HillsSurface s(p);
      },
      "wavelength_y");
  expectConfigError(
      [] {
        SaddleParams p;
        p.radius = -1.0;
        SaddleSurface s(p);
      },
      "radius");
  expectConfigError(
      [] {
        SaddleParams p;
        p.domain = squareBox(3.0, 3.0);
        SaddleSurface s(p);
      },
      "domain");
  expectConfigError(
      [] {
        RoadParams p;
        p.bank_wavelength = -2.0;
        RoadSurface s(p);
      },
      "bank_wavelength");
  expectConfigError(
      [&] {
        RoadParams p;
        p.cross_amplitude = inf;
        RoadSurface s(p);
      },
      "cross_amplitude");
}

}  // namespace
}  // namespace ommpc::surfaces
