// Finite but huge tangents: the exponential maps either return a valid point or throw
// NonFiniteError naming the operation; they never return a NaN quaternion / vector.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include <unsupported/Eigen/AutoDiff>
#include "ommpc/manifold/rn.hpp"
#include "ommpc/manifold/s2.hpp"
#include "ommpc/manifold/so2.hpp"
#include "ommpc/manifold/so3.hpp"
#include "ommpc/manifold/so3_generic.hpp"

namespace ommpc {
namespace {

template <class F>
void expectNonFinite(F&& f, const char* name) {
  try {
    f();
    FAIL() << "no exception from " << name;
  } catch (const NonFiniteError& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
}

TEST(ManifoldHostile, So3HugeTangentThrows) {
  const SO3 so3;
  const Rotation x = Rotation::exp(Eigen::Vector3d(0.1, -0.2, 0.3));
  for (double big : {1e155, 1e200, 1e300, std::numeric_limits<double>::max()}) {
    const Eigen::Vector3d w(big, -0.5 * big, 0.25);
    expectNonFinite([&] { (void)so3.boxplus(x, w); }, "SO3::boxplus");
    expectNonFinite([&] { (void)so3.oplus(x, w); }, "SO3::oplus");
    expectNonFinite([&] { (void)Rotation::exp(w); }, "Rotation::exp");
    Eigen::Matrix3d Gx, Gf;
    expectNonFinite([&] { (void)so3.oplusWithJacobians(x, w, Gx, Gf); }, "SO3::oplus");
    expectNonFinite([&] { (void)so3::expQuaternion(w); }, "so3::exp");
    expectNonFinite([&] { (void)so3::expMatrix(w); }, "so3::exp");
    expectNonFinite([&] { (void)so3::rightJacobian(w); }, "so3::");
    expectNonFinite([&] { (void)so3::rightJacobianInverse(w); }, "so3::");
    expectNonFinite([&] { (void)so3.Gx(x, w); }, "so3::");
    expectNonFinite([&] { (void)so3.Gf(x, w); }, "so3::");
    // the generic-scalar Exp that systems write f(x ⊞ δx, u) with, in double and in AutoDiff
    expectNonFinite([&] { (void)so3::expMatrixT<double>(w); }, "so3::expMatrixT");
    using AD = Eigen::AutoDiffScalar<Eigen::Vector3d>;
    const Eigen::Matrix<AD, 3, 1> wa(AD(w.x(), 3, 0), AD(w.y(), 3, 1), AD(w.z(), 3, 2));
    expectNonFinite([&] { (void)so3::expMatrixT<AD>(wa); }, "so3::expMatrixT");
  }
  // Non-finite input to the free functions too.
  const Eigen::Vector3d nan(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
  expectNonFinite([&] { (void)so3::expQuaternion(nan); }, "so3::exp");
  expectNonFinite([&] { (void)so3::expMatrixT<double>(nan); }, "so3::expMatrixT");
}

TEST(ManifoldHostile, So3LargeButRepresentableTangentIsARotation) {
  const SO3 so3;
  for (double big : {1e3, 1e50, 1e100, 1e150}) {
    const Eigen::Vector3d w(big, -0.5 * big, 0.25 * big);
    const Rotation y = so3.boxplus(Rotation(), w);
    EXPECT_TRUE(y.quaternion().coeffs().allFinite()) << big;
    EXPECT_NEAR(y.quaternion().norm(), 1.0, 1e-12) << big;
    EXPECT_NO_THROW(so3.validate(y));
    const Eigen::Matrix3d E = so3::expMatrixT<double>(w);  // the generic Exp too
    EXPECT_TRUE(E.allFinite()) << big;
    EXPECT_NEAR((E.transpose() * E - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12) << big;
  }
}

TEST(ManifoldHostile, S2HugeTangentThrows) {
  const S2 s2;
  const UnitVector3 x = UnitVector3::fromDirection(Eigen::Vector3d(1.0, 2.0, 3.0));
  expectNonFinite([&] { (void)s2.boxplus(x, Eigen::Vector2d(1e200, 1.0)); }, "S2::boxplus");
  expectNonFinite([&] { (void)s2.oplus(x, Eigen::Vector3d(1e200, 1.0, 0.0)); }, "S2::oplus");
  expectNonFinite([&] { (void)s2.Gx(x, Eigen::Vector3d(1e200, 1.0, 0.0)); }, "so3::");
  expectNonFinite([&] { (void)s2.Gf(x, Eigen::Vector3d(1e200, 1.0, 0.0)); }, "so3::");
  const UnitVector3 y = s2.boxplus(x, Eigen::Vector2d(1e100, -3e99));
  EXPECT_TRUE(y.vector().allFinite());
  EXPECT_NO_THROW(s2.validate(y));
}

TEST(ManifoldHostile, So2AndRnHugeSteps) {
  const SO2 so2;
  // SO(2) wraps any finite angle.
  const Angle a = so2.boxplus(Angle::fromRadians(3.0), SO2::Tangent(1e300));
  EXPECT_TRUE(std::isfinite(a.radians()));
  EXPECT_NO_THROW(so2.validate(a));
  // R^n: a sum that overflows is not a point.
  const R3 r3;
  const Eigen::Vector3d x = Eigen::Vector3d::Constant(1.5e308);
  expectNonFinite([&] { (void)r3.boxplus(x, Eigen::Vector3d::Constant(1.5e308)); }, "Rn::boxplus");
  expectNonFinite([&] { (void)r3.oplus(x, Eigen::Vector3d::Constant(1.5e308)); }, "Rn::oplus");
  EXPECT_TRUE(r3.boxplus(x, Eigen::Vector3d::Constant(-1e308)).allFinite());
}

}  // namespace
}  // namespace ommpc
