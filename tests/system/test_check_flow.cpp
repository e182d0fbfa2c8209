// checkFlow (system/check_flow.hpp): it must catch the S² mistake of writing q̇ = ω × q as the
// flow (on S² f is the rotation-vector rate ω itself), pass correct flows on every primitive,
// and name the component; and the Jacobian-method checks of the controller's settings.
#include <gtest/gtest.h>

#include "ommpc/models/instances.hpp"
#include "ommpc/system/check_flow.hpp"

namespace {

using namespace ommpc;
using models::Pendulum;

Eigen::Matrix<double, 6, 1> pendulumRate(const Pendulum& p, const Pendulum::Point& x,
                                         const Pendulum::Input& u) {
  const Eigen::Vector3d& q = x.get<"q">().vector();
  const Eigen::Vector3d& w = x.get<"w">();
  Eigen::Matrix<double, 6, 1> d;
  d << w.cross(q), u - p.gravityOverLength() * q.cross(Eigen::Vector3d::UnitZ());
  return d;
}

// The mistake: the flow of q written as q̇ = ω × q rather than ω.
struct QdotAsFlow {
  using State = Pendulum::State;
  using Input = Pendulum::Input;
  static constexpr int kInputDim = 3;
  State M;
  const State& manifold() const { return M; }
  State::Flow flow(const State::Point& x, const Input& u) const {
    State::Flow f;
    f << x.get<"w">().cross(x.get<"q">().vector()), u;
    return f;
  }
};

TEST(CheckFlow, PendulumFlowMatchesItsPhysics) {
  for (double gamma : {0.0, 9.81}) {
    const Pendulum p(gamma);
    const FlowCheckReport r =
        checkFlow(p, [&](const auto& x, const auto& u) { return pendulumRate(p, x, u); });
    EXPECT_TRUE(r.ok) << r.message;
    EXPECT_LT(r.maxError, 1e-6);
  }
}

TEST(CheckFlow, CatchesQdotWrittenAsTheS2Flow) {
  const Pendulum p(0.0);
  const QdotAsFlow wrong;
  const FlowCheckReport r =
      checkFlow(wrong, [&](const auto& x, const auto& u) { return pendulumRate(p, x, u); });
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.message.find("component 'q' (S2)"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("rotation-vector rate"), std::string::npos) << r.message;
  EXPECT_THROW(requireFlowMatches(
                   wrong, [&](const auto& x, const auto& u) { return pendulumRate(p, x, u); }),
               ConfigError);
}

TEST(CheckFlow, QuadrotorOnSO3AndAWrongRotationRate) {
  const models::Quadrotor quad;
  // Ṙ = R ⌊ω⌋ (body rate); the mistake Ṙ = ⌊ω⌋ R (a world rate) must be caught.
  const auto rate = [&](bool world) {
    return [&quad, world](const models::Quadrotor::Point& x, const models::Quadrotor::Input& u) {
      const Eigen::Matrix3d R = x.get<"R">().matrix();
      const Eigen::Vector3d w = u.tail<3>();
      const Eigen::Matrix3d Rd =
          world ? Eigen::Matrix3d(so3::hat(w) * R) : Eigen::Matrix3d(R * so3::hat(w));
      Eigen::Matrix<double, 15, 1> d;
      d.head<3>() = x.get<"v">();
      d.segment<3>(3) = quad.flow(x, u).segment<3>(3);
      d.tail<9>() = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Rd.data());
      return d;
    };
  };
  const auto good = checkFlow(quad, rate(false));
  EXPECT_TRUE(good.ok) << good.message;
  const auto bad = checkFlow(quad, rate(true));
  ASSERT_FALSE(bad.ok);
  EXPECT_NE(bad.message.find("component 'R' (SO(3))"), std::string::npos) << bad.message;
  EXPECT_NE(bad.message.find("body angular rate"), std::string::npos) << bad.message;
}

TEST(CheckFlow, WrongSizeOfXdotIsAnError) {
  const Pendulum p;
  EXPECT_THROW(
      checkFlow(p, [](const auto&, const auto&) { return Eigen::Vector3d::Zero().eval(); }),
      ConfigError);
}

// A system with f only: Best is numeric, asking for autodiff or analytic is a ConfigError at
// construction (not a throw inside the first step).
struct FlowOnly {
  using State = R3;
  using Input = Eigen::Vector3d;
  static constexpr int kInputDim = 3;
  State M;
  const State& manifold() const { return M; }
  State::Flow flow(const State::Point& x, const Input& u) const { return u - 0.5 * x; }
};

TEST(JacobianMethod, UnsupportedMethodIsAConfigError) {
  static_assert(bestJacobianMethod<FlowOnly>() == JacobianMethod::Numeric);
  OnManifoldMpc<FlowOnly>::Settings s;
  EXPECT_EQ(OnManifoldMpc<FlowOnly>(FlowOnly{}, s).jacobianMethod(), JacobianMethod::Numeric);
  s.jacobians = JacobianMethod::AutoDiff;
  try {
    OnManifoldMpc<FlowOnly> mpc(FlowOnly{}, s);
    FAIL() << "autodiff without flowLocal was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("flowLocal"), std::string::npos) << e.what();
  }
  s.jacobians = JacobianMethod::Analytic;
  EXPECT_THROW(OnManifoldMpc<FlowOnly>(FlowOnly{}, s), ConfigError);
}

}  // namespace
