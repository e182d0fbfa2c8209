// OnManifoldMpc on the quadrotor: settings validation, closed-loop convergence along an
// aggressive (flipping) reference, the command is the QP optimum (KKT), no heap allocation in a
// step, invalid measurements are errors, and a failed solve yields the documented safe command.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <ommpc/models/instances.hpp>
#include <ommpc/models/quadrotor.hpp>
#include <ommpc/qp/kkt.hpp>
#include <random>

#include "support/count_allocations.hpp"

namespace ommpc {
namespace {

using models::Quadrotor;
using Mpc = OnManifoldMpc<Quadrotor>;

Mpc::Settings paperSettings(const Quadrotor& q, int N = 8) {
  Mpc::Settings s;
  s.horizon = N;
  s.dt = 0.01;
  s.Q = models::paperStateWeight();
  s.P = s.Q;
  s.R = models::paperInputWeight();
  s.uMin = q.inputLowerBound();
  s.uMax = q.inputUpperBound();
  return s;
}

// A reference that satisfies the discrete model: rates up to ~9 rad/s, several full turns.
struct Reference {
  std::vector<Quadrotor::Point> x;
  std::vector<Quadrotor::Input> u;
};
Reference flipReference(const Quadrotor& q, int steps, double dt) {
  Reference r;
  Quadrotor::Point x = q.manifold().identity();
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    const Quadrotor::Input u(14.0 + 6.0 * std::sin(1.3 * t), 8.0 * std::sin(2.0 * t),
                             6.0 * std::cos(1.7 * t), 2.0 * std::sin(0.9 * t));
    r.x.push_back(x);
    r.u.push_back(u);
    x = discreteStep(q, x, u, dt);
  }
  return r;
}

double attitudeErrorDeg(const Quadrotor::Point& a, const Quadrotor::Point& b) {
  return SO3().boxminus(a.get<"R">(), b.get<"R">()).norm() * 180.0 / 3.14159265358979;
}

TEST(Controller, SettingsAreValidated) {
  const Quadrotor q;
  auto s = paperSettings(q);
  s.horizon = 0;
  EXPECT_THROW(Mpc(q, s), ConfigError);
  s = paperSettings(q);
  s.dt = -0.01;
  EXPECT_THROW(Mpc(q, s), ConfigError);
  s = paperSettings(q);
  s.Q(4, 4) = -1.0;
  EXPECT_THROW(Mpc(q, s), ConfigError);
  s = paperSettings(q);
  s.R(0, 1) = 0.3;  // not symmetric
  EXPECT_THROW(Mpc(q, s), ConfigError);
  s = paperSettings(q);
  s.uMin[2] = 20.0;  // above uMax
  EXPECT_THROW(Mpc(q, s), ConfigError);
  try {
    s = paperSettings(q);
    s.P.setZero();
    Mpc mpc(q, s);
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("P is not positive definite"), std::string::npos)
        << e.what();
  }
}

TEST(Controller, ConvergesAlongAFlippingReferenceAndCommandsAreQpOptimal) {
  const Quadrotor q;
  Mpc mpc(q, paperSettings(q));
  const double dt = 0.01;
  const int steps = 400, N = 8;
  const Reference ref = flipReference(q, steps + N, dt);
  // Start 0.3 m, 0.5 m/s and ~17° off.
  Quadrotor::Point x = q.manifold().boxplus(
      ref.x[0],
      (Eigen::Matrix<double, 9, 1>() << 0.3, -0.2, 0.1, 0.5, 0, 0, 0.2, -0.2, 0.1).finished());
  double maxLateErr = 0.0, maxLateAtt = 0.0;
  for (int k = 0; k < steps; ++k) {
    const auto& r = mpc.step(x, std::span(ref.x).subspan(k, N + 1), std::span(ref.u).subspan(k, N));
    ASSERT_EQ(r.status, qp::Status::Solved) << "step " << k << ": " << r.message;
    ASSERT_FALSE(r.fallback);
    ASSERT_TRUE(r.u.allFinite());
    EXPECT_TRUE((r.u.array() >= q.inputLowerBound().array() - 1e-9).all());
    EXPECT_TRUE((r.u.array() <= q.inputUpperBound().array() + 1e-9).all());
    // The command is u^d_0 + δu_0 of a KKT point of the QP.
    const auto kkt = qp::kktResiduals(mpc.lastQp(), mpc.lastSolution());
    EXPECT_LT(kkt.max(), 1e-8) << "step " << k;
    EXPECT_LT((r.u - (ref.u[k] + mpc.lastSolution().u[0])).norm(), 1e-12);
    // The first predicted state is the measured one.
    EXPECT_LT((q.manifold().ambient(r.predicted[0]) - q.manifold().ambient(x)).norm(), 1e-12);
    x = discreteStep(q, x, r.u, dt);
    if (k >= 250) {  // after 2.5 s; the paper's weights pull in a 0.4 m / 17° error slowly
      maxLateErr = std::max(maxLateErr, (x.get<"p">() - ref.x[k + 1].get<"p">()).norm());
      maxLateAtt = std::max(maxLateAtt, attitudeErrorDeg(x, ref.x[k + 1]));
    }
  }
  EXPECT_LT(maxLateErr, 0.01);
  EXPECT_LT(maxLateAtt, 1.0);
}

TEST(Controller, CallableReferenceEqualsWindow) {
  const Quadrotor q;
  Mpc a(q, paperSettings(q)), b(q, paperSettings(q));
  const Reference ref = flipReference(q, 20, 0.01);
  const auto x = q.manifold().boxplus(ref.x[0], Eigen::Matrix<double, 9, 1>::Constant(0.05));
  const auto ua = a.step(x, ref.x, ref.u).u;
  const auto ub = b.step(x, 0.0, [&](double t, Quadrotor::Point& xd, Quadrotor::Input& ud) {
                     const int k = static_cast<int>(std::lround(t / 0.01));
                     xd = ref.x[k];
                     ud = ref.u[k];
                   }).u;
  EXPECT_LT((ua - ub).norm(), 1e-14);
}

TEST(Controller, StepDoesNotAllocate) {
  const Quadrotor q;
  for (int N : {8, 20}) {
    Mpc mpc(q, paperSettings(q, N));
    const Reference ref = flipReference(q, 200 + N, 0.01);
    Quadrotor::Point x = q.manifold().boxplus(ref.x[0], Eigen::Matrix<double, 9, 1>::Constant(0.2));
    for (int k = 0; k < 5; ++k) {  // warm up
      x = discreteStep(
          q, x, mpc.step(x, std::span(ref.x).subspan(k, N + 1), std::span(ref.u).subspan(k, N)).u,
          0.01);
    }
    const long before = g_allocations.load();
    for (int k = 5; k < 200; ++k) {
      const auto& r =
          mpc.step(x, std::span(ref.x).subspan(k, N + 1), std::span(ref.u).subspan(k, N));
      x = discreteStep(q, x, r.u, 0.01);
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << "N = " << N;
  }
}

TEST(Controller, InvalidMeasurementsAndReferencesAreErrors) {
  const Quadrotor q;
  Mpc mpc(q, paperSettings(q));
  const Reference ref = flipReference(q, 10, 0.01);
  Quadrotor::Point bad = ref.x[0];
  bad.get<"p">().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(mpc.step(bad, ref.x, ref.u), NonFiniteError);
  EXPECT_THROW(mpc.step(ref.x[0], std::span(ref.x).first(5), ref.u), ConfigError);
  Reference badRef = ref;
  badRef.u[3][1] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(mpc.step(ref.x[0], badRef.x, badRef.u), NonFiniteError);
}

TEST(Controller, FailedSolveGivesTheDocumentedSafeCommand) {
  const Quadrotor q;
  auto s = paperSettings(q);
  s.solver.maxIterations = 1;  // cannot converge with active bounds
  s.solver.kind = qp::SolverKind::InteriorPoint;
  Mpc mpc(q, s);
  const Reference ref = flipReference(q, 10, 0.01);
  const auto x = q.manifold().boxplus(
      ref.x[0], (Eigen::Matrix<double, 9, 1>() << 2, 2, 2, 3, 3, 3, 1, 1, 1).finished());
  const auto& r = mpc.step(x, ref.x, ref.u);
  ASSERT_NE(r.status, qp::Status::Solved);
  EXPECT_TRUE(r.fallback);
  EXPECT_TRUE(r.u.allFinite());
  const Quadrotor::Input expected =
      ref.u[0].cwiseMax(q.inputLowerBound()).cwiseMin(q.inputUpperBound());
  EXPECT_LT((r.u - expected).norm(), 1e-15);
}

TEST(Controller, ControlPeriodAFractionOfTheStep) {
  // At 400 Hz with Δt = 10 ms: the window is sampled from the current time, the warm start is the
  // previous plan shifted by a quarter stage (it must not change the optimum: the commands equal
  // a cold-started controller's), and planAt interpolates the plan between stages.
  const Quadrotor q;
  auto s = paperSettings(q, 12);
  Mpc warm(q, s);
  s.warmStart = false;
  Mpc cold(q, s);
  const double dt = 0.01, Tc = 0.0025;
  const Reference ref = flipReference(q, 400, dt);
  auto sample = [&](double t, Quadrotor::Point& xd, Quadrotor::Input& ud) {
    const double kf = t / dt;
    const int k = std::min(static_cast<int>(kf), 398);
    const double a = kf - k;
    xd = q.manifold().boxplus(ref.x[k], a * q.manifold().boxminus(ref.x[k + 1], ref.x[k]));
    ud = (1 - a) * ref.u[k] + a * ref.u[k + 1];
  };
  Quadrotor::Point x = q.manifold().boxplus(ref.x[0], Eigen::Matrix<double, 9, 1>::Constant(0.1));
  double err = 0.0;
  for (int i = 0; i < 800; ++i) {
    const double t = i * Tc;
    const auto& rw = warm.step(x, t, sample);
    const auto& rc = cold.step(x, t, sample);
    ASSERT_EQ(rw.status, qp::Status::Solved) << "t = " << t;
    ASSERT_LT((rw.u - rc.u).norm(), 1e-7 * (1.0 + rc.u.norm())) << "t = " << t;
    // planAt: linear between stages
    const Quadrotor::Input mid = warm.planAt(0.25);
    ASSERT_LT((mid - (0.75 * rw.plan[0] + 0.25 * rw.plan[1])).norm(), 1e-12);
    x = discreteStep(q, x, rw.u, Tc, Discretization::Midpoint);
    Quadrotor::Point xr;
    Quadrotor::Input ur;
    sample(t + Tc, xr, ur);
    err = q.manifold().boxminus(x, xr).head<3>().norm();
  }
  EXPECT_LT(err, 0.03);  // from 0.17 m
}

}  // namespace
}  // namespace ommpc
