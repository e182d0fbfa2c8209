// EXPECT: ^$
// The positive control of the compile-fail tests: a correct system with every hook compiles
// (this test passes only when the compiler prints nothing).
#include "ommpc/models/pendulum.hpp"
#include "ommpc/models/quadrotor.hpp"
#include "ommpc/system/jacobians.hpp"

static_assert(ommpc::System<ommpc::models::Pendulum>);
static_assert(ommpc::HasAnalyticJacobians<ommpc::models::Pendulum>);
static_assert(ommpc::HasLocalFlow<ommpc::models::Pendulum>);
static_assert(ommpc::checkSystemHooks<ommpc::models::Pendulum>());
static_assert(ommpc::HasGenericBoxplus<ommpc::models::Pendulum::State>);
// SO(3) declares both manifold hooks (oplusWithJacobians, boxplusJacobianInverse).
static_assert(ommpc::checkSystemHooks<ommpc::models::Quadrotor>());
int main() {}
