// The quadrotor with its rate loop: analytic Jacobians against automatic differentiation and
// finite differences, the lag responses, the reference command, parameter validation.
#include <gtest/gtest.h>

#include <ommpc/models/quadrotor_rate_loop.hpp>
#include <ommpc/system/jacobians.hpp>
#include <random>

namespace ommpc::models {
namespace {

static_assert(System<QuadrotorRateLoop>);
static_assert(HasAnalyticJacobians<QuadrotorRateLoop>);
static_assert(HasLocalFlow<QuadrotorRateLoop>);

TEST(QuadrotorRateLoop, AnalyticEqualsAutoDiffAndFiniteDifferences) {
  for (auto frame : {FrameConvention::EnuFlu, FrameConvention::NedFrd})
    for (const Eigen::Vector3d& drag :
         {Eigen::Vector3d::Zero().eval(), Eigen::Vector3d(0.4, 0.4, 0.1),
          Eigen::Vector3d(0.7, 0.3, 1.1)}) {
      QuadrotorParams p;
      p.frame = frame;
      p.drag = drag;
      // a yaw time constant of its own, so that an axis mixed up shows
      const QuadrotorRateLoop q(Quadrotor(p), RateLoopParams{0.035, 0.018, 0.09});
      std::mt19937_64 rng(31);
      std::uniform_real_distribution<double> a(0.5, 39.0), w(-14.0, 14.0);
      std::normal_distribution<double> vel(0.0, 5.0);
      for (int i = 0; i < 300; ++i) {
        auto x = q.manifold().random(rng);
        x.get<"v">() = Eigen::Vector3d(vel(rng), vel(rng), vel(rng));
        const QuadrotorRateLoop::Input u(a(rng), w(rng), w(rng), w(rng));
        FlowJacobianX<QuadrotorRateLoop> Ja, Jd, Jn;
        FlowJacobianU<QuadrotorRateLoop> Ua, Ud, Un;
        flowJacobians(q, x, u, Ja, Ua, JacobianMethod::Analytic);
        flowJacobians(q, x, u, Jd, Ud, JacobianMethod::AutoDiff);
        flowJacobians(q, x, u, Jn, Un, JacobianMethod::Numeric);
        EXPECT_LT((Ja - Jd).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LT((Ua - Ud).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LT((Ja - Jn).cwiseAbs().maxCoeff(), 1e-5);
        EXPECT_LT((Ua - Un).cwiseAbs().maxCoeff(), 1e-5);
        EXPECT_LT(
            (q.flowLocal<double>(x, Eigen::Matrix<double, 13, 1>::Zero(), u) - q.flow(x, u)).norm(),
            1e-12);
      }
    }
}

TEST(QuadrotorRateLoop, KinematicPartAndLagResponse) {
  QuadrotorParams kp;
  kp.drag = Eigen::Vector3d(0.4, 0.4, 0.1);  // the kinematic part carries the drag
  const Quadrotor kin(kp);
  const QuadrotorRateLoop q(kin, RateLoopParams{0.03, 0.02});
  std::mt19937_64 rng(32);
  const auto x9 = kin.manifold().random(rng);
  const Eigen::Vector3d w(1.0, -2.0, 0.5);
  const double a = 11.0;
  const auto x = QuadrotorRateLoop::extend(x9, w, a);
  const QuadrotorRateLoop::Input u(15.0, 3.0, 0.0, -1.0);
  const auto f = q.flow(x, u);
  // with the lag states as inputs, the kinematic model's flow
  const auto fk = kin.flow(x9, Quadrotor::Input(a, w.x(), w.y(), w.z()));
  EXPECT_LT((f.head<9>() - fk).norm(), 1e-12);
  EXPECT_LT((f.segment<3>(9) - (u.tail<3>() - w) / 0.03).norm(), 1e-12);
  EXPECT_NEAR(f[12], (15.0 - a) / 0.02, 1e-12);
  // the reference command keeps a lag on a ramp: y = r(t), c = r + τ ṙ gives ẏ = ṙ
  const auto c = q.referenceCommand(w, Eigen::Vector3d(2, 0, 0), a, 5.0);
  const auto fr = q.flow(x, c);
  EXPECT_LT((fr.segment<3>(9) - Eigen::Vector3d(2, 0, 0)).norm(), 1e-12);
  EXPECT_NEAR(fr[12], 5.0, 1e-12);
}

TEST(QuadrotorRateLoop, YawHasItsOwnTimeConstant) {
  const Quadrotor kin;
  const QuadrotorRateLoop q(kin, RateLoopParams{0.03, 0.02, 0.12});
  EXPECT_EQ(q.lag().rateTimeConstants(), Eigen::Vector3d(0.03, 0.03, 0.12));
  EXPECT_EQ(RateLoopParams{}.rateTimeConstants(), Eigen::Vector3d::Constant(0.03));  // 0: τ_ω
  std::mt19937_64 rng(33);
  const Eigen::Vector3d w(1.0, -2.0, 0.5);
  const auto x = QuadrotorRateLoop::extend(kin.manifold().random(rng), w, 9.0);
  const QuadrotorRateLoop::Input u(9.0, 3.0, 0.0, -1.0);
  const auto f = q.flow(x, u);
  EXPECT_NEAR(f[9], (3.0 - 1.0) / 0.03, 1e-12);
  EXPECT_NEAR(f[10], (0.0 + 2.0) / 0.03, 1e-12);
  EXPECT_NEAR(f[11], (-1.0 - 0.5) / 0.12, 1e-12);
  // the reference command leads each axis by its own time constant
  const auto c = q.referenceCommand(w, Eigen::Vector3d(2, -1, 3), 9.0, 0.0);
  EXPECT_LT((q.flow(x, c).segment<3>(9) - Eigen::Vector3d(2, -1, 3)).norm(), 1e-12);
}

TEST(QuadrotorRateLoop, RejectsBadTimeConstants) {
  EXPECT_THROW(QuadrotorRateLoop(Quadrotor(), RateLoopParams{0.0, 0.02}), ConfigError);
  EXPECT_THROW(QuadrotorRateLoop(Quadrotor(), RateLoopParams{0.03, -1.0}), ConfigError);
  EXPECT_THROW(QuadrotorRateLoop(Quadrotor(), RateLoopParams{std::nan(""), 0.02}), ConfigError);
  EXPECT_THROW(QuadrotorRateLoop(Quadrotor(), RateLoopParams{0.03, 0.02, -0.1}), ConfigError);
  EXPECT_THROW(QuadrotorRateLoop(Quadrotor(), RateLoopParams{0.03, 0.02, 1e-6}), ConfigError);
}

}  // namespace
}  // namespace ommpc::models
