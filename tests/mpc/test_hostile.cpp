// OnManifoldMpc under hostile settings and states: bounds that are not bounds, a state too far
// away to predict, horizons too long to allocate. The command is always finite.
#include <gtest/gtest.h>

#include <limits>
#include <ommpc/models/instances.hpp>
#include <ommpc/models/quadrotor.hpp>
#include <string>

namespace ommpc {
namespace {

using models::Quadrotor;
using Mpc = OnManifoldMpc<Quadrotor>;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Mpc::Settings settings(const Quadrotor& q, int N = 8) {
  Mpc::Settings s;
  s.horizon = N;
  s.Q = models::paperStateWeight();
  s.P = s.Q;
  s.R = models::paperInputWeight();
  s.uMin = q.inputLowerBound();
  s.uMax = q.inputUpperBound();
  return s;
}

void expectConfigError(const Quadrotor& q, const Mpc::Settings& s, const char* needle) {
  try {
    Mpc mpc(q, s);
    FAIL() << "no exception (" << needle << ")";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ControllerHostile, BoundsThatAreNotBoundsAreRejected) {
  const Quadrotor q;
  auto s = settings(q);
  s.uMin[1] = kInf;
  s.uMax[1] = kInf;
  expectConfigError(q, s, "u_min");
  s = settings(q);
  s.uMin[0] = -kInf;
  s.uMax[0] = -kInf;
  expectConfigError(q, s, "u_max");
  s = settings(q);
  s.uMin[2] = kNaN;
  expectConfigError(q, s, "NaN");
  s = settings(q);
  s.uMax[3] = kNaN;
  expectConfigError(q, s, "NaN");
  // One-sided and absent bounds are legitimate.
  s = settings(q);
  s.uMin[0] = -kInf;
  s.uMax[1] = kInf;
  s.uMin[2] = -kInf;
  s.uMax[2] = kInf;
  EXPECT_NO_THROW(Mpc(q, s));
}

TEST(ControllerHostile, SolverSettingsAreValidated) {
  const Quadrotor q;
  auto s = settings(q);
  s.solver.tolerance = kNaN;
  expectConfigError(q, s, "tolerance");
  s = settings(q);
  s.solver.tolerance = -1.0;
  expectConfigError(q, s, "tolerance");
}

// No input bounds and a state 1e200 m from the reference: the QP's numbers overflow. The step
// must not report Solved with NaN predictions; it reports a failure and the safe command.
TEST(ControllerHostile, StateTooFarAwayIsNotSolved) {
  const Quadrotor q;
  auto s = settings(q);
  s.uMin.setConstant(-kInf);
  s.uMax.setConstant(kInf);
  for (qp::SolverKind kind : {qp::SolverKind::Auto, qp::SolverKind::InteriorPoint}) {
    s.solver.kind = kind;
    Mpc mpc(q, s);
    std::vector<Quadrotor::Point> xd(9, q.manifold().identity());
    std::vector<Quadrotor::Input> ud(8, q.hoverInput());
    for (double far : {1e150, 1e200, 1e300}) {
      Quadrotor::Point x = q.manifold().identity();
      x.get<"p">() = Eigen::Vector3d(far, -far, 0.5 * far);
      const auto& r = mpc.step(x, xd, ud);
      EXPECT_TRUE(r.u.allFinite()) << far;
      if (r.status == qp::Status::Solved) {
        for (const auto& p : r.predicted)
          EXPECT_TRUE(q.manifold().ambient(p).allFinite()) << "Solved with a non-finite prediction";
        for (const auto& u : r.plan) EXPECT_TRUE(u.allFinite());
      } else {
        EXPECT_TRUE(r.fallback);
      }
    }
  }
}

TEST(ControllerHostile, HorizonHasALimitCheckedBeforeAllocating) {
  const Quadrotor q;
  auto s = settings(q);
  s.horizon = 100000000;  // 1e8 stages: tens of GB
  expectConfigError(q, s, "maxHorizon");
  s.horizon = std::numeric_limits<int>::max();
  expectConfigError(q, s, "maxHorizon");
  // Raising the limit is a setting.
  s = settings(q, 40);
  s.maxHorizon = 30;
  expectConfigError(q, s, "maxHorizon");
  s.maxHorizon = 40;
  EXPECT_NO_THROW(Mpc(q, s));
}

}  // namespace
}  // namespace ommpc
