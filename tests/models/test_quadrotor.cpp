// The quadrotor model: analytic Jacobians (eq. 16) against automatic differentiation and
// finite differences, the two frame conventions, parameter validation.
#include <gtest/gtest.h>

#include <ommpc/models/quadrotor.hpp>
#include <ommpc/system/jacobians.hpp>
#include <random>

namespace ommpc::models {
namespace {

static_assert(System<Quadrotor>);
static_assert(HasAnalyticJacobians<Quadrotor>);
static_assert(HasLocalFlow<Quadrotor>);

Quadrotor::Input randomInput(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> a(0.5, 39.0), w(-14.0, 14.0);
  return Quadrotor::Input(a(rng), w(rng), w(rng), w(rng));
}

// The drag diagonals the Jacobian tests run with: none, the realistic plant's, an anisotropic one.
const Eigen::Vector3d kDragCases[] = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0.4, 0.4, 0.1),
                                      Eigen::Vector3d(0.7, 0.3, 1.1)};

class QuadrotorJacobians
    : public ::testing::TestWithParam<std::tuple<FrameConvention, Eigen::Vector3d>> {};

TEST_P(QuadrotorJacobians, AnalyticEqualsAutoDiffAndFiniteDifferences) {
  QuadrotorParams p;
  p.frame = std::get<0>(GetParam());
  p.drag = std::get<1>(GetParam());
  const Quadrotor q(p);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> vel(0.0, 5.0);
  for (int i = 0; i < 500; ++i) {
    auto x = q.manifold().random(rng);
    x.get<"v">() = Eigen::Vector3d(vel(rng), vel(rng), vel(rng));  // flight speeds
    const auto u = randomInput(rng);
    FlowJacobianX<Quadrotor> Ja, Jd, Jn;
    FlowJacobianU<Quadrotor> Ua, Ud, Un;
    flowJacobians(q, x, u, Ja, Ua, JacobianMethod::Analytic);
    flowJacobians(q, x, u, Jd, Ud, JacobianMethod::AutoDiff);
    flowJacobians(q, x, u, Jn, Un, JacobianMethod::Numeric);
    EXPECT_LT((Ja - Jd).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((Ua - Ud).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((Ja - Jn).cwiseAbs().maxCoeff(), 1e-6 * 40);
    EXPECT_LT((Ua - Un).cwiseAbs().maxCoeff(), 1e-6);
    // flowLocal at δx = 0 is the flow itself
    EXPECT_LT(
        (q.flowLocal<double>(x, Eigen::Matrix<double, 9, 1>::Zero(), u) - q.flow(x, u)).norm(),
        1e-12);
    // flowAndJacobians agrees with flow and flowJacobians
    Quadrotor::Flow f;
    FlowJacobianX<Quadrotor> Jb;
    FlowJacobianU<Quadrotor> Ub;
    q.flowAndJacobians(x, u, f, Jb, Ub);
    EXPECT_LT((f - q.flow(x, u)).norm(), 1e-12);
    EXPECT_EQ(Jb, Ja);
    EXPECT_EQ(Ub, Ua);
  }
}

INSTANTIATE_TEST_SUITE_P(FramesAndDrag, QuadrotorJacobians,
                         ::testing::Combine(::testing::Values(FrameConvention::EnuFlu,
                                                              FrameConvention::NedFrd),
                                            ::testing::ValuesIn(kDragCases)));

TEST(Quadrotor, DragIsMinusRDRtV) {
  for (auto frame : {FrameConvention::EnuFlu, FrameConvention::NedFrd}) {
    QuadrotorParams p0;
    p0.frame = frame;
    QuadrotorParams p = p0;
    p.drag = Eigen::Vector3d(0.4, 0.5, 0.1);
    const Quadrotor q0(p0), q(p);
    EXPECT_FALSE(q0.hasDrag());
    EXPECT_TRUE(q.hasDrag());
    std::mt19937_64 rng(14);
    for (int i = 0; i < 50; ++i) {
      const auto x = q.manifold().random(rng);
      const auto u = randomInput(rng);
      const Eigen::Matrix3d R = x.get<"R">().matrix();
      const Eigen::Vector3d expected = -R * p.drag.asDiagonal() * R.transpose() * x.get<"v">();
      EXPECT_LT((q.flow(x, u).segment<3>(3) - q0.flow(x, u).segment<3>(3) - expected).norm(),
                1e-12);
      // the rest of the flow is untouched
      EXPECT_EQ(q.flow(x, u).head<3>(), q0.flow(x, u).head<3>());
      EXPECT_EQ(q.flow(x, u).tail<3>(), q0.flow(x, u).tail<3>());
    }
  }
}

TEST(Quadrotor, NegativeOrNonFiniteDragIsAConfigError) {
  QuadrotorParams p;
  p.drag = Eigen::Vector3d(0.4, -0.1, 0.1);
  EXPECT_THROW(Quadrotor{p}, ConfigError);
  p.drag = Eigen::Vector3d(0.4, std::nan(""), 0.1);
  EXPECT_THROW(Quadrotor{p}, ConfigError);
  p.drag = Eigen::Vector3d(0.4, 0.4, 0.1);
  EXPECT_NO_THROW(Quadrotor{p});
}

TEST(Quadrotor, PaperConventionIsEq14) {
  QuadrotorParams p;
  p.frame = FrameConvention::NedFrd;
  const Quadrotor q(p);
  std::mt19937_64 rng(12);
  const auto x = q.manifold().random(rng);
  const Quadrotor::Input u(12.0, 0.1, 0.2, 0.3);
  const Eigen::Vector3d g(0, 0, 9.81);
  const Eigen::Vector3d vdot = g - u[0] * (x.get<"R">().matrix() * Eigen::Vector3d::UnitZ());
  EXPECT_LT((q.flow(x, u).segment<3>(3) - vdot).norm(), 1e-12);
  // eq. (16a): the velocity/attitude block is a_T R ⌊e3⌋
  FlowJacobianX<Quadrotor> J;
  FlowJacobianU<Quadrotor> Ju;
  q.flowJacobians(x, u, J, Ju);
  EXPECT_LT(
      (J.block<3, 3>(3, 6) - u[0] * x.get<"R">().matrix() * so3::hat(Eigen::Vector3d::UnitZ()))
          .norm(),
      1e-12);
  EXPECT_LT((Ju.block<3, 1>(3, 0) + x.get<"R">().matrix().col(2)).norm(), 1e-15);
}

TEST(Quadrotor, HoverIsAnEquilibriumInBothConventions) {
  for (auto frame : {FrameConvention::EnuFlu, FrameConvention::NedFrd}) {
    QuadrotorParams p;
    p.frame = frame;
    const Quadrotor q(p);
    const auto x = q.manifold().identity();
    EXPECT_LT(q.flow(x, q.hoverInput()).norm(), 1e-12);
  }
}

TEST(Quadrotor, FrameConversionCommutesWithTheFlow) {
  QuadrotorParams enuP, nedP;
  nedP.frame = FrameConvention::NedFrd;
  enuP.drag = nedP.drag = Eigen::Vector3d(0.4, 0.3, 0.1);  // D diagonal: F D F = D
  const Quadrotor enu(enuP), ned(nedP);
  std::mt19937_64 rng(13);
  for (int i = 0; i < 100; ++i) {
    const auto x = enu.manifold().random(rng);
    const auto u = randomInput(rng);
    const auto a = convertFrames(discreteStep(enu, x, u, 0.01));
    const auto b = discreteStep(ned, convertFrames(x), convertFrames(u), 0.01);
    EXPECT_LT((enu.manifold().ambient(a) - enu.manifold().ambient(b)).cwiseAbs().maxCoeff(), 1e-12);
    // an involution
    EXPECT_LT((enu.manifold().ambient(convertFrames(convertFrames(x))) - enu.manifold().ambient(x))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-14);
  }
}

TEST(Quadrotor, PaperWeightsAreSecVIA4) {
  const Eigen::Matrix<double, 9, 9> Q = paperStateWeight();
  EXPECT_TRUE(Q.isDiagonal());
  EXPECT_EQ(Q(0, 0), 15000.0);
  EXPECT_EQ(Q(5, 5), 40.0);
  EXPECT_EQ(Q(8, 8), 80.0);
  EXPECT_EQ(paperInputWeight().diagonal(), Eigen::Vector4d(0.5, 0.6, 0.6, 0.6));
}

TEST(Quadrotor, InvalidParametersAreConfigErrors) {
  QuadrotorParams p;
  p.thrustMax = 5.0;  // below gravity
  EXPECT_THROW(Quadrotor{p}, ConfigError);
  p = QuadrotorParams{};
  p.gravity = std::nan("");
  EXPECT_THROW(Quadrotor{p}, ConfigError);
  p = QuadrotorParams{};
  p.hoverThrottle = 1.5;
  EXPECT_THROW(Quadrotor{p}, ConfigError);
  const Quadrotor q;
  EXPECT_THROW(
      q.makeState(Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d::Zero(), Rotation()),
      NonFiniteError);
  EXPECT_NEAR(q.throttle(9.81), 0.5, 1e-15);
}

}  // namespace
}  // namespace ommpc::models
