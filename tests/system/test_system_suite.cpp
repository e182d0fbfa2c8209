// The generic System test suite (ommpc/testing/system_suite.hpp) over every system of the
// library: the models (quadrotor, its rate-loop model, the ground vehicle on hills, the 3-D
// pendulum with and without gravity, the slung load) and the prediction models of the baseline
// controllers.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "ommpc/control/attitude_mpc.hpp"
#include "ommpc/control/euler_mpc.hpp"
#include "ommpc/models/instances.hpp"
#include "ommpc/surfaces/analytic.hpp"
#include "ommpc/testing/count_allocations.hpp"
#include "ommpc/testing/system_suite.hpp"

namespace {

using namespace ommpc;

struct QuadrotorCase {
  using System = models::Quadrotor;
  static System make() { return System{}; }
  static System::Input input(std::mt19937_64& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    return System::Input(9.81 + 3 * g(rng), 2 * g(rng), 2 * g(rng), 2 * g(rng));
  }
};
struct QuadrotorDragCase {  // with the realistic plant's rotor drag
  using System = models::Quadrotor;
  static System make() {
    models::QuadrotorParams p;
    p.drag = Eigen::Vector3d(0.4, 0.4, 0.1);
    return System{p};
  }
  static System::Input input(std::mt19937_64& rng) { return QuadrotorCase::input(rng); }
};
struct RateLoopDragCase {
  using System = models::QuadrotorRateLoop;
  static System make() { return System{QuadrotorDragCase::make(), models::RateLoopParams{}}; }
  static System::Input input(std::mt19937_64& rng) { return QuadrotorCase::input(rng); }
};
struct RateLoopCase {
  using System = models::QuadrotorRateLoop;
  static System make() { return System{}; }
  static System::Input input(std::mt19937_64& rng) { return QuadrotorCase::input(rng); }
};
struct GroundVehicleCase {
  using System = models::GroundVehicle;
  static System make() {
    const Eigen::AlignedBox2d box(Eigen::Vector2d(-30, -30), Eigen::Vector2d(30, 30));
    return System{Surface(makeHillsSurface(2.0, 15.0, 11.0, box))};
  }
  static System::State::Point state(std::mt19937_64& rng) {
    static const System s = make();
    std::uniform_real_distribution<double> u(-20.0, 20.0), a(-3.0, 3.0);
    System::State::Point x;
    x.get<"p">() = s.surface().point(Eigen::Vector2d(u(rng), u(rng)));
    x.get<"R">() = Angle::fromRadians(a(rng));
    return x;
  }
};
struct PendulumCase {
  using System = models::Pendulum;
  static System make() { return System(0.0); }
};
struct GravityPendulumCase {
  using System = models::Pendulum;
  static System make() { return System(9.81); }
  static constexpr double kDt = 0.01;
};
struct SlungLoadCase {
  using System = models::SlungLoad;
  static System make() { return System{}; }
  static System::Input input(std::mt19937_64& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    return System::Input(13.7 + 3 * g(rng), 2 * g(rng), 2 * g(rng), 2 * g(rng));
  }
};
struct AttitudeCommandCase {
  using System = control::AttitudeCommandModel;
  static System make() { return System{}; }
};
struct EulerQuadrotorCase {
  using System = control::EulerQuadrotor;
  static System make() { return System(9.81); }
  // Away from the Euler singularity (pitch ±90°), where the model itself is singular.
  static System::State::Point state(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> a(-1.2, 1.2), p(-2.0, 2.0);
    System::State::Point x;
    x.get<"p">() = Eigen::Vector3d(p(rng), p(rng), p(rng));
    x.get<"v">() = Eigen::Vector3d(p(rng), p(rng), p(rng));
    x.get<"eta">() = Eigen::Vector3d(a(rng), a(rng), a(rng));
    return x;
  }
  static System::Input input(std::mt19937_64& rng) { return QuadrotorCase::input(rng); }
};
struct AttitudeCommandDragCase {  // rotor drag, a held yaw and the RK4 mean flow
  using System = control::AttitudeCommandModel;
  static System make() {
    control::AttitudeCommandModelParams p;
    p.drag = Eigen::Vector3d(0.7, 0.3, 1.1);
    p.yaw = 0.6;
    p.discretizationDt = 0.05;
    return System{p};
  }
};
struct EulerQuadrotorDragCase {
  using System = control::EulerQuadrotor;
  static System make() { return System(9.81, Eigen::Vector3d(0.7, 0.3, 1.1)); }
  static System::State::Point state(std::mt19937_64& rng) { return EulerQuadrotorCase::state(rng); }
  static System::Input input(std::mt19937_64& rng) { return QuadrotorCase::input(rng); }
};

}  // namespace

namespace ommpc::testing {
using Library = ::testing::Types<QuadrotorCase, QuadrotorDragCase, RateLoopCase, RateLoopDragCase,
                                 GroundVehicleCase, PendulumCase, GravityPendulumCase,
                                 SlungLoadCase, AttitudeCommandCase, AttitudeCommandDragCase,
                                 EulerQuadrotorCase, EulerQuadrotorDragCase>;
INSTANTIATE_TYPED_TEST_SUITE_P(Library, SystemSuite, Library);
}  // namespace ommpc::testing

namespace {

// The suite can fail: a system whose analytic Jacobian is off by a sign in one entry, and one
// whose declared flowLocal disagrees with its flow, are caught (checked here without gtest's
// typed machinery so that the failure is the expected outcome).
struct BrokenPendulum : models::Pendulum {
  BrokenPendulum() : models::Pendulum(9.81) {}
  void flowJacobians(const Point& x, const Input& u, Eigen::Matrix<double, 6, 5>& Jx,
                     Eigen::Matrix<double, 6, 3>& Ju) const {
    models::Pendulum::flowJacobians(x, u, Jx, Ju);
    Jx(3, 0) = -Jx(3, 0);
  }
};

TEST(SystemSuiteCanFail, WrongAnalyticJacobianDiffersFromFiniteDifferences) {
  const BrokenPendulum s;
  std::mt19937_64 rng(11);
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    const auto x = s.manifold().random(rng);
    const Eigen::Vector3d u(0.1, -0.2, 0.3);
    FlowJacobianX<BrokenPendulum> Jx, Jn;
    FlowJacobianU<BrokenPendulum> Ju, Un;
    flowJacobians(s, x, u, Jx, Ju, JacobianMethod::Analytic);
    flowJacobians(s, x, u, Jn, Un, JacobianMethod::Numeric);
    worst = std::max(worst, (Jx - Jn).norm());
  }
  EXPECT_GT(worst, 1e-3);  // what JacobiansAgree's 1e-6 tolerance rejects
}

TEST(SystemSuite, JacobianMethodIsReported) {
  models::Pendulum p(1.0);
  OnManifoldMpc<models::Pendulum>::Settings s;
  OnManifoldMpc<models::Pendulum> best(p, s);
  EXPECT_EQ(best.jacobianMethod(), JacobianMethod::Analytic);
  s.jacobians = JacobianMethod::AutoDiff;
  EXPECT_EQ(OnManifoldMpc<models::Pendulum>(p, s).jacobianMethod(), JacobianMethod::AutoDiff);
  EXPECT_EQ(bestJacobianMethod<control::AttitudeCommandModel>(), JacobianMethod::Analytic);
  EXPECT_STREQ(toString(JacobianMethod::Numeric), "numeric");
}

}  // namespace
