// The ground vehicle on a surface (eqs. 17–21): analytic Jacobians against automatic
// differentiation and finite differences on several surfaces, steep ones included; the body
// frame follows the surface; the 3-D velocity x_b v_x is tangent to the surface.
#include <gtest/gtest.h>

#include <ommpc/models/ground_vehicle.hpp>
#include <ommpc/system/jacobians.hpp>
#include <random>

namespace ommpc::models {
namespace {

static_assert(System<GroundVehicle>);
static_assert(HasAnalyticJacobians<GroundVehicle>);
static_assert(HasLocalFlow<GroundVehicle>);

Eigen::AlignedBox2d box(double r) {
  return Eigen::AlignedBox2d(Eigen::Vector2d(-r, -r), Eigen::Vector2d(r, r));
}

std::vector<Surface> surfaces() {
  // z = 2 sin(0.7 x) cos(0.5 y) + 0.3 x y − 0.1 x²: slopes up to ~5 on the box.
  auto steep = std::make_shared<FunctionSurface>(
      [](const Eigen::Vector2d& p) {
        return 2 * std::sin(0.7 * p.x()) * std::cos(0.5 * p.y()) + 0.3 * p.x() * p.y() -
               0.1 * p.x() * p.x();
      },
      [](const Eigen::Vector2d& p) {
        return Eigen::Vector2d(
            1.4 * std::cos(0.7 * p.x()) * std::cos(0.5 * p.y()) + 0.3 * p.y() - 0.2 * p.x(),
            -std::sin(0.7 * p.x()) * std::sin(0.5 * p.y()) + 0.3 * p.x());
      },
      [](const Eigen::Vector2d& p) {
        Eigen::Matrix2d H;
        const double xy = -0.7 * std::cos(0.7 * p.x()) * std::sin(0.5 * p.y()) + 0.3;
        H << -0.98 * std::sin(0.7 * p.x()) * std::cos(0.5 * p.y()) - 0.2, xy, xy,
            -0.5 * std::sin(0.7 * p.x()) * std::cos(0.5 * p.y());
        return H;
      },
      box(8), "steep");
  return {Surface(makePlaneSurface(0.0, 0.0, 0.0, box(50))),
          Surface(makePlaneSurface(1.0, 0.4, -0.3, box(50))),
          Surface(makeHillsSurface(2.0, 15.0, 11.0, box(50))), Surface(steep)};
}

TEST(GroundVehicle, AnalyticJacobiansEqualAutoDiffAndFiniteDifferences) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> v(-3.0, 3.0), w(-2.0, 2.0);
  for (const Surface& s : surfaces()) {
    SCOPED_TRACE(s.function().name());
    const GroundVehicle g(s);
    for (int i = 0; i < 300; ++i) {
      auto x = g.manifold().random(rng);
      // stay 1e-3 inside the domain so that finite differences can step
      const auto b = s.function().domainBox();
      const Eigen::Vector2d xy = x.get<"p">()
                                     .xy()
                                     .cwiseMax((b.min().array() + 1e-3).matrix())
                                     .cwiseMin((b.max().array() - 1e-3).matrix());
      x.get<"p">() = s.point(xy);
      const GroundVehicle::Input u(v(rng), w(rng));
      FlowJacobianX<GroundVehicle> Ja, Jd, Jn;
      FlowJacobianU<GroundVehicle> Ua, Ud, Un;
      flowJacobians(g, x, u, Ja, Ua, JacobianMethod::Analytic);
      flowJacobians(g, x, u, Jd, Ud, JacobianMethod::AutoDiff);
      flowJacobians(g, x, u, Jn, Un, JacobianMethod::Numeric);
      EXPECT_LT((Ja - Jd).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((Ua - Ud).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((Ja - Jn).cwiseAbs().maxCoeff(), 1e-6);
      EXPECT_LT((Ua - Un).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
}

TEST(GroundVehicle, BodyFrameFollowsTheSurfaceAndVelocityIsTangent) {
  std::mt19937_64 rng(32);
  for (const Surface& s : surfaces()) {
    const GroundVehicle g(s);
    for (int i = 0; i < 200; ++i) {
      const auto x = g.manifold().random(rng);
      const Eigen::Matrix3d B = g.bodyAxes(x);
      EXPECT_LT((B.transpose() * B - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_NEAR(B.determinant(), 1.0, 1e-12);
      const Eigen::Vector2d h = s.local(x.get<"p">()).gradient;
      const Eigen::Vector3d normal = Eigen::Vector3d(-h.x(), -h.y(), 1.0).normalized();
      EXPECT_LT((B.col(2) - normal).norm(), 1e-12);
      // f's planar part is the projection of x_b v_x, and x_b v_x is tangent: its z rate is h·ṗ_xy.
      const double vx = 2.4;
      const auto f = g.flow(x, GroundVehicle::Input(vx, 0.3));
      const Eigen::Vector3d vel3 = vx * B.col(0);
      EXPECT_LT((vel3.head<2>() - f.head<2>()).norm(), 1e-12);
      EXPECT_NEAR(vel3.z(), h.dot(f.head<2>()), 1e-12);
      EXPECT_NEAR(vel3.dot(normal), 0.0, 1e-12);
      // the yaw rate about z is the projection of ω_z z_b onto z (β ω_z)
      EXPECT_NEAR(f[2], 0.3 * normal.z(), 1e-12);
    }
  }
}

TEST(GroundVehicle, OnAPlaneItIsAUnicycle) {
  const GroundVehicle g(Surface(makePlaneSurface(0.0, 0.0, 0.0, box(10))));
  const auto x = g.makeState(Eigen::Vector2d(1.0, 2.0), 0.5);
  const auto f = g.flow(x, GroundVehicle::Input(2.0, -0.7));
  EXPECT_LT((f - Eigen::Vector3d(2.0 * std::cos(0.5), 2.0 * std::sin(0.5), -0.7)).norm(), 1e-15);
  EXPECT_THROW(g.makeState(Eigen::Vector2d(11.0, 0.0), 0.0), DomainError);
}

}  // namespace
}  // namespace ommpc::models
