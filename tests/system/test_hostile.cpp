// discreteStep with finite but huge inputs: a NonFiniteError, never a NaN state.
#include <gtest/gtest.h>

#include <ommpc/models/quadrotor.hpp>
#include <ommpc/system/system.hpp>

namespace ommpc {
namespace {

using models::Quadrotor;

TEST(SystemHostile, HugeRateThrowsInsteadOfNaN) {
  const Quadrotor q;
  const Quadrotor::Point x = q.manifold().identity();
  for (Discretization d : {Discretization::Euler, Discretization::Midpoint}) {
    const Quadrotor::Input u(9.81, 1e200, 0.0, 0.0);
    EXPECT_THROW((void)discreteStep(q, x, u, 0.01, d), NonFiniteError);
    // A huge but representable rotation step is a rotation.
    const Quadrotor::Input w(9.81, 1e100, -2e99, 0.0);
    Quadrotor::Point y;
    ASSERT_NO_THROW(y = discreteStep(q, x, w, 0.01, d));
    EXPECT_NO_THROW(q.manifold().validate(y));
  }
  // A position that overflows.
  Quadrotor::Point far = x;
  far.get<"p">().setConstant(1.7e308);
  far.get<"v">().setConstant(1.7e308);
  EXPECT_THROW((void)discreteStep(q, far, q.hoverInput(), 1.0), NonFiniteError);
}

}  // namespace
}  // namespace ommpc
