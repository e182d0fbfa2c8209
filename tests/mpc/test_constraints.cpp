// Stage constraints of the on-manifold MPC: every robot constraint's Jacobians against central
// differences on the manifold; the QP rows the MPC builds are the linearization about the
// previous plan (values and slopes against the nonlinear rows); hard and soft constraints hold
// in closed loop (tilt cone through a flip, a pillar on a straight line, a floor); the input-rate
// limit holds on every applied command, the safe command included; settings are validated; a
// constrained step does not allocate.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <ommpc/models/ground_vehicle_constraints.hpp>
#include <ommpc/models/instances.hpp>
#include <ommpc/models/quadrotor.hpp>
#include <ommpc/models/quadrotor_constraints.hpp>
#include <ommpc/models/quadrotor_rate_loop.hpp>
#include <ommpc/surfaces/analytic.hpp>
#include <random>

#include "support/count_allocations.hpp"
#include "support/quadrotor_settings.hpp"

namespace ommpc {
namespace {

using models::Quadrotor;
using Mpc = OnManifoldMpc<Quadrotor>;
constexpr double kPi = 3.14159265358979323846;
double kInfD() {
  return std::numeric_limits<double>::infinity();
}

// Central differences of row j of c at (x, u) on the manifold, against the analytic H_x, H_u.
template <System S>
void expectJacobians(const S& sys, const StageConstraint<S>& c, const typename S::State::Point& x,
                     const typename S::Input& u, const typename StageConstraint<S>::Stage& st,
                     double tol = 1e-6) {
  using C = StageConstraint<S>;
  const auto& M = sys.manifold();
  constexpr int n = C::n, m = C::m;
  for (int j = 0; j < c.rows(); ++j) {
    typename C::RowX Hx, hx;
    typename C::RowU Hu, hu;
    c.evaluate(j, sys, x, u, st, Hx, Hu);
    const double e = 1e-6;
    for (int i = 0; i < n; ++i) {
      Eigen::Matrix<double, n, 1> d = Eigen::Matrix<double, n, 1>::Zero();
      d[i] = e;
      const double hp = c.evaluate(j, sys, M.boxplus(x, d), u, st, hx, hu);
      const double hm = c.evaluate(j, sys, M.boxplus(x, -d), u, st, hx, hu);
      EXPECT_NEAR(Hx[i], (hp - hm) / (2 * e), tol) << c.name() << " row " << j << " dx " << i;
    }
    for (int i = 0; i < m; ++i) {
      typename S::Input du = S::Input::Zero();
      du[i] = e;
      const double hp = c.evaluate(j, sys, x, u + du, st, hx, hu);
      const double hm = c.evaluate(j, sys, x, u - du, st, hx, hu);
      EXPECT_NEAR(Hu[i], (hp - hm) / (2 * e), tol) << c.name() << " row " << j << " du " << i;
    }
  }
}

template <System S>
void checkQuadrotorConstraints(const S& sys, const models::QuadrotorFrame& frame) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  const models::TiltConstraint<S> tilt(35.0 * kPi / 180.0, frame);
  const models::BoxGeofence<S> box(Eigen::Vector3d(-1, -kInfD(), 0.2),
                                   Eigen::Vector3d(2, 3, kInfD()));
  EXPECT_EQ(box.rows(), 4);
  const models::SpeedConstraint<S> speed(4.0);
  const models::KeepOutConstraint<S> sphere(Eigen::Vector3d(1, 2, 3), 0.5, false, frame, "s");
  const models::KeepOutConstraint<S> pillar(Eigen::Vector3d(1, 2, 3), 0.5, true, frame, "c");
  for (int trial = 0; trial < 20; ++trial) {
    auto x = sys.manifold().random(rng);
    x.template get<"p">() = Eigen::Vector3d(g(rng), g(rng), g(rng));
    x.template get<"v">() = Eigen::Vector3d(g(rng), g(rng), g(rng));
    const typename S::Input u = S::Input::Random();
    const typename StageConstraint<S>::Stage st{1, 0.0, &x, &u};
    for (const StageConstraint<S>* c :
         std::initializer_list<const StageConstraint<S>*>{&tilt, &box, &speed, &sphere, &pillar})
      expectJacobians(sys, *c, x, u, st);
    // the tilt row's value is cos θ_max − cos(angle between thrust axis and up)
    typename StageConstraint<S>::RowX Hx;
    typename StageConstraint<S>::RowU Hu;
    const Eigen::Vector3d b = frame.thrustSign * (x.template get<"R">().matrix().col(2));
    EXPECT_NEAR(tilt.evaluate(0, sys, x, u, st, Hx, Hu),
                std::cos(35.0 * kPi / 180.0) - b.dot(frame.up), 1e-12);
    // the pillar ignores the vertical offset; the sphere does not
    const Eigen::Vector3d d = x.template get<"p">() - Eigen::Vector3d(1, 2, 3);
    EXPECT_NEAR(pillar.evaluate(0, sys, x, u, st, Hx, Hu),
                0.5 - (d - frame.up * frame.up.dot(d)).norm(), 1e-12);
    EXPECT_NEAR(sphere.evaluate(0, sys, x, u, st, Hx, Hu), 0.5 - d.norm(), 1e-12);
  }
}

TEST(Constraints, QuadrotorJacobiansMatchCentralDifferences) {
  const Quadrotor enu;
  checkQuadrotorConstraints(enu, models::QuadrotorFrame{});
  models::QuadrotorParams ned;
  ned.frame = models::FrameConvention::NedFrd;
  const Quadrotor qn(ned);
  checkQuadrotorConstraints(qn, models::QuadrotorFrame{-Eigen::Vector3d::UnitZ(), -1.0});
  const models::QuadrotorRateLoop lagged;
  checkQuadrotorConstraints(lagged, models::QuadrotorFrame{});
}

TEST(Constraints, GroundVehicleJacobiansMatchCentralDifferences) {
  const models::GroundVehicle ugv(
      Surface(std::make_shared<surfaces::HillsSurface>(surfaces::HillsParams{1.0, 6.0, 8.0})));
  const models::LaneConstraint lane(0.5);
  const models::LateralAccelerationConstraint lat(3.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  for (int trial = 0; trial < 20; ++trial) {
    const auto x = ugv.makeState({U(rng), U(rng)}, U(rng));
    const auto xd = ugv.makeState({U(rng), U(rng)}, U(rng));
    const models::GroundVehicle::Input u(U(rng), U(rng)), ud = u;
    const StageConstraint<models::GroundVehicle>::Stage st{1, 0.0, &xd, &ud};
    expectJacobians(ugv, lane, x, u, st);
    expectJacobians(ugv, lat, x, u, st);
    StageConstraint<models::GroundVehicle>::RowX Hx;
    StageConstraint<models::GroundVehicle>::RowU Hu;
    const double psi = xd.get<"R">().radians();
    const double e =
        Eigen::Vector2d(-std::sin(psi), std::cos(psi)).dot(x.get<"p">().xy() - xd.get<"p">().xy());
    EXPECT_NEAR(lane.evaluate(0, ugv, x, u, st, Hx, Hu), e - 0.5, 1e-12);
    EXPECT_NEAR(lane.evaluate(1, ugv, x, u, st, Hx, Hu), -e - 0.5, 1e-12);
    EXPECT_NEAR(lat.evaluate(0, ugv, x, u, st, Hx, Hu), u[0] * u[1] - 3.0, 1e-12);
  }
}

Mpc::Settings settings(const Quadrotor& q, int N = 20) {
  return testing::paperQuadrotorSettings(q, N);
}

double tiltDeg(const Quadrotor::Point& x) {
  return std::acos(std::clamp(x.get<"R">().matrix()(2, 2), -1.0, 1.0)) * 180.0 / kPi;
}

// A reference that flies a loop (the thrust axis turns through 360° about world x).
void loopReference(double t, Quadrotor::Point& x, Quadrotor::Input& u) {
  const double w = 2.0 * kPi / 2.0;  // one turn in 2 s
  const double a = w * t;
  x = Quadrotor().manifold().identity();
  x.get<"p">() = Eigen::Vector3d(0.0, std::sin(a), 1.0 - std::cos(a));
  x.get<"v">() = Eigen::Vector3d(0.0, w * std::cos(a), w * std::sin(a));
  x.get<"R">() = Rotation::exp(Eigen::Vector3d(a, 0.0, 0.0));
  u = Quadrotor::Input(9.81 + w * w, w, 0.0, 0.0);
}

TEST(Constraints, LinearizedRowsMatchTheNonlinearRowsAtThePlan) {
  const Quadrotor q;
  auto s = settings(q, 10);
  auto tilt = std::make_shared<models::TiltConstraint<Quadrotor>>(0.6, models::QuadrotorFrame{});
  s.constraints = {tilt};
  Mpc mpc(q, s);
  EXPECT_EQ(mpc.constraintRows(), 1);
  Quadrotor::Point x = q.manifold().identity();
  const Quadrotor::Point xd0 = x;
  for (int i = 0; i < 5; ++i) {
    const auto& r = mpc.step(x, 0.01 * i, loopReference);
    ASSERT_EQ(r.status, qp::Status::Solved) << r.message;
    x = discreteStep(q, x, r.u, 0.01, Discretization::Midpoint);
  }
  // the rows at the previous plan: at δx = δx̄ the row's value is h(x̄), and its slope is H_x J
  const auto prev = mpc.lastResult().predicted;
  const auto& r = mpc.step(x, 0.05, loopReference);
  ASSERT_EQ(r.status, qp::Status::Solved);
  const auto& Qp = mpc.lastQp();
  EXPECT_EQ(Qp.ng[0], 0);  // state-only: not at the measured stage
  StageConstraint<Quadrotor>::RowX Hx;
  StageConstraint<Quadrotor>::RowU Hu;
  for (int k = 1; k <= 10; ++k) {
    ASSERT_EQ(Qp.ng[k], 1);
    Quadrotor::Point xd;
    Quadrotor::Input ud;
    loopReference(0.05 + 0.01 * k, xd, ud);
    const Quadrotor::Point xbar = k + 1 <= 10 ? prev[k + 1] : prev[10];
    const Eigen::Matrix<double, 9, 1> db = q.manifold().boxminus(xbar, xd);
    const StageConstraint<Quadrotor>::Stage st{k, 0.0, &xd, &ud};
    const double hbar = tilt->evaluate(0, q, xbar, ud, st, Hx, Hu);
    EXPECT_NEAR(Qp.C[k].row(0).dot(db) - Qp.d[k][0], hbar, 1e-9) << "stage " << k;
    // first order: the row predicts h at a nearby point of the error coordinates
    Eigen::Matrix<double, 9, 1> step = Eigen::Matrix<double, 9, 1>::Zero();
    step.tail<3>() = Eigen::Vector3d(1e-4, -2e-4, 1e-4);
    const double hn = tilt->evaluate(0, q, q.manifold().boxplus(xd, db + step), ud, st, Hx, Hu);
    EXPECT_NEAR(Qp.C[k].row(0).dot(db + step) - Qp.d[k][0], hn, 1e-7) << "stage " << k;
  }
  (void)xd0;
}

// A dash along x: 3 m in 1.2 s on a quintic (rest to rest), peak acceleration 12 m/s², so the
// reference pitches to 51° and back; the thrust axis is along (a, 0, g), R = Ry(θ), θ = atan2(a,
// g).
void dash(double t, Quadrotor::Point& x, Quadrotor::Input& u) {
  const double T = 1.2, L = 3.0, g = 9.81;
  const double tau = std::clamp(t / T, 0.0, 1.0);
  const double p = L * tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
  const double v = L / T * 30 * tau * tau * (1 - tau) * (1 - tau);
  const double a = L / (T * T) * 60 * tau * (1 - tau) * (1 - 2 * tau);
  const double j = t < T ? L / (T * T * T) * 60 * (1 - 6 * tau + 6 * tau * tau) : 0.0;
  x = Quadrotor().manifold().identity();
  x.get<"p">() = Eigen::Vector3d(p, 0.0, 1.0);
  x.get<"v">() = Eigen::Vector3d(v, 0.0, 0.0);
  x.get<"R">() = Rotation::exp(Eigen::Vector3d(0, std::atan2(a, g), 0));
  u = Quadrotor::Input(std::hypot(a, g), 0.0, g * j / (a * a + g * g), 0.0);
}

TEST(Constraints, TiltConeHoldsThroughADashInClosedLoop) {
  const Quadrotor q;
  const double maxTilt = 35.0;
  for (const bool soft : {false, true}) {
    auto s = settings(q);
    auto tilt = std::make_shared<models::TiltConstraint<Quadrotor>>(maxTilt * kPi / 180.0,
                                                                    models::QuadrotorFrame{});
    if (soft) tilt->l1 = 1e5;
    s.constraints = {tilt};
    s.linearizeAbout = LinearizeAbout::Plan;
    Mpc mpc(q, s);
    Mpc free(q, settings(q));
    Quadrotor::Point x0, x;
    Quadrotor::Input u0;
    dash(0.0, x0, u0);
    x = x0;
    Quadrotor::Point y = x0;
    double worst = 0.0, worstFree = 0.0;
    int failures = 0;
    for (int i = 0; i < 300; ++i) {
      const auto& r = mpc.step(x, 0.01 * i, dash);
      failures += r.status != qp::Status::Solved;
      x = discreteStep(q, x, r.u, 0.01, Discretization::Midpoint);
      worst = std::max(worst, tiltDeg(x));
      y = discreteStep(q, y, free.step(y, 0.01 * i, dash).u, 0.01, Discretization::Midpoint);
      worstFree = std::max(worstFree, tiltDeg(y));
    }
    EXPECT_EQ(failures, 0) << "soft " << soft;
    EXPECT_LE(worst, maxTilt + 1.0) << "soft " << soft;
    EXPECT_GT(worst, maxTilt - 1.0) << "soft " << soft;  // the cone was active
    EXPECT_GT(worstFree, 45.0);  // without it the vehicle tilts as the reference does
    EXPECT_LT((x.get<"p">() - Eigen::Vector3d(3, 0, 1)).norm(), 0.02);  // and arrives
  }
}

// Linearized about the plan, the QP's cost gradient at (ε, η) = 0 is the gradient of the nonlinear
// cost Σ ‖(x̄_k ⊞ ε_k) ⊟ x^d_k‖²_Q + ‖ū_k + η_k − u^d_k‖²_R (central differences), its x_0 is 0
// (the rollout starts at the measurement) and its defects vanish (the rollout obeys the model).
TEST(Constraints, PlanLinearizationGradientMatchesTheNonlinearCost) {
  const Quadrotor q;
  auto s = settings(q, 10);
  s.linearizeAbout = LinearizeAbout::Plan;
  // anisotropic attitude weights: with an isotropic block J_r⁻ᵀ(e) W e = W e hides the transport
  s.Q.diagonal().tail<3>() = Eigen::Vector3d(80.0, 30.0, 5.0);
  s.P = s.Q;
  Mpc mpc(q, s);
  Quadrotor::Point x;
  Quadrotor::Input u0;
  dash(0.0, x, u0);
  x.get<"R">() = Rotation::exp(Eigen::Vector3d(0.3, -0.2, 0.4));  // far off: a real error
  x.get<"p">() += Eigen::Vector3d(0.2, -0.1, 0.3);
  for (int i = 0; i < 3; ++i) {
    const auto& r = mpc.step(x, 0.3 + 0.01 * i, dash);
    ASSERT_EQ(r.status, qp::Status::Solved);
    x = discreteStep(q, x, r.u, 0.01, Discretization::Midpoint);
  }
  const auto prevPlan = mpc.lastResult().plan;
  (void)mpc.step(x, 0.33, dash);
  const auto& Qp = mpc.lastQp();
  EXPECT_LT(Qp.x0.norm(), 1e-12);
  // the rollout of the shifted plan from x, as the MPC builds it
  std::vector<Quadrotor::Point> xb(11);
  std::vector<Quadrotor::Input> ub(10);
  xb[0] = x;
  for (int k = 0; k < 10; ++k) {
    ub[k] = prevPlan[std::min(k + 1, 9)];
    xb[k + 1] = discreteStep(q, xb[k], ub[k], 0.01, Discretization::Midpoint);
    EXPECT_LT(Qp.c[k].norm(), 1e-9) << "defect at stage " << k;
  }
  const auto& M = q.manifold();
  for (int k = 0; k <= 10; ++k) {
    Quadrotor::Point xd;
    Quadrotor::Input ud;
    dash(0.33 + 0.01 * k, xd, ud);
    const Eigen::Matrix<double, 9, 9> W = k < 10 ? s.Q : s.P;
    const auto cost = [&](const Eigen::Matrix<double, 9, 1>& e) {
      const Eigen::Matrix<double, 9, 1> r = M.boxminus(M.boxplus(xb[k], e), xd);
      return r.dot(W * r);
    };
    for (int i = 0; i < 9; ++i) {
      Eigen::Matrix<double, 9, 1> e = Eigen::Matrix<double, 9, 1>::Zero();
      e[i] = 1e-6;
      const double fd = (cost(e) - cost(-e)) / 2e-6;
      EXPECT_NEAR(Qp.q[k][i], fd, 1e-5 * (1.0 + std::abs(fd))) << "stage " << k << " i " << i;
    }
    // Gauss–Newton: the Hessian is 2 TᵀWT with T the residual's Jacobian (central differences)
    Eigen::Matrix<double, 9, 9> T;
    for (int i = 0; i < 9; ++i) {
      Eigen::Matrix<double, 9, 1> e = Eigen::Matrix<double, 9, 1>::Zero();
      e[i] = 1e-6;
      T.col(i) =
          (M.boxminus(M.boxplus(xb[k], e), xd) - M.boxminus(M.boxplus(xb[k], -e), xd)) / 2e-6;
    }
    EXPECT_LT((Qp.Q[k] - 2.0 * T.transpose() * W * T).norm(), 1e-6 * Qp.Q[k].norm()) << k;
    if (k < 10) {
      const Eigen::Vector4d rfd = 2.0 * s.R * (ub[k] - ud);
      EXPECT_LT((Qp.r[k] - rfd).norm(), 1e-9 * (1.0 + rfd.norm())) << "stage " << k;
    }
  }
}

// Without constraints the two linearizations fly a flip equally well on the ideal plant.
TEST(Constraints, PlanLinearizationTracksLikeTheReferenceOne) {
  const Quadrotor q;
  double err[2] = {0.0, 0.0};
  for (const int mode : {0, 1}) {
    auto s = settings(q);
    s.linearizeAbout = mode ? LinearizeAbout::Plan : LinearizeAbout::Reference;
    Mpc mpc(q, s);
    Quadrotor::Point x, xd;
    Quadrotor::Input ud;
    dash(0.0, x, ud);
    x.get<"p">() += Eigen::Vector3d(0.3, -0.2, 0.1);  // start off the reference
    x.get<"R">() = Rotation::exp(Eigen::Vector3d(0.5, 0.2, -0.3));
    for (int i = 0; i < 200; ++i) {
      const auto& r = mpc.step(x, 0.01 * i, dash);
      ASSERT_EQ(r.status, qp::Status::Solved) << "mode " << mode << " step " << i;
      x = discreteStep(q, x, r.u, 0.01, Discretization::Midpoint);
      dash(0.01 * (i + 1), xd, ud);
      if (i >= 100) err[mode] = std::max(err[mode], (x.get<"p">() - xd.get<"p">()).norm());
    }
  }
  EXPECT_LT(err[0], 0.01);
  EXPECT_LT(err[1], 0.01);
}

// A straight line through a pillar: the vehicle goes around it and rejoins the line.
TEST(Constraints, KeepOutPillarIsAvoidedInClosedLoop) {
  const Quadrotor q;
  auto s = settings(q);
  const Eigen::Vector3d c(2.0, 0.05, 0.0);
  auto pillar = std::make_shared<models::KeepOutConstraint<Quadrotor>>(
      c, 0.4, true, models::QuadrotorFrame{}, "pillar");
  pillar->l1 = 1e5;
  s.constraints = {pillar};
  Mpc mpc(q, s);
  const auto line = [](double t, Quadrotor::Point& x, Quadrotor::Input& u) {
    x = Quadrotor().manifold().identity();
    x.get<"p">() = Eigen::Vector3d(std::min(t, 4.0), 0.0, 1.0);
    x.get<"v">() = Eigen::Vector3d(t < 4.0 ? 1.0 : 0.0, 0.0, 0.0);
    u = Quadrotor::Input(9.81, 0, 0, 0);
  };
  Quadrotor::Point x = q.manifold().identity();
  x.get<"p">() = Eigen::Vector3d(0, 0, 1);
  double clearance = 1e9;
  for (int i = 0; i < 600; ++i) {
    const auto& r = mpc.step(x, 0.01 * i, line);
    EXPECT_EQ(r.status, qp::Status::Solved) << r.message;
    x = discreteStep(q, x, r.u, 0.01, Discretization::Midpoint);
    clearance = std::min(clearance, (x.get<"p">() - c).head<2>().norm() - 0.4);
  }
  EXPECT_GT(clearance, -0.01);
  EXPECT_LT((x.get<"p">() - Eigen::Vector3d(4, 0, 1)).norm(), 0.05);  // back on the line's end
}

TEST(Constraints, InputRateLimitHoldsOnEveryCommand) {
  const Quadrotor q;
  auto s = settings(q, 10);
  s.uRateMax = Quadrotor::Input(200.0, 50.0, 50.0, 50.0);
  Mpc mpc(q, s);
  Quadrotor::Point x = q.manifold().identity();
  const double period = 0.0025;  // 400 Hz with Δt = 10 ms
  Quadrotor::Input prev = Quadrotor::Input::Zero();
  bool first = true;
  double maxJump = 0.0;
  for (int i = 0; i < 800; ++i) {
    const auto& r = mpc.step(x, period * i, loopReference);
    if (!first) {
      const Quadrotor::Input rate = (r.u - prev).cwiseAbs() / period;
      for (int j = 0; j < 4; ++j)
        EXPECT_LE(rate[j], s.uRateMax[j] * (1 + 1e-9)) << "step " << i << " input " << j;
      maxJump = std::max(maxJump, rate[1] / s.uRateMax[1]);
    }
    first = false;
    prev = r.u;
    x = discreteStep(q, x, r.u, period, Discretization::Midpoint);
  }
  EXPECT_GT(maxJump, 0.99);  // the limit was active
  // the same time twice: no time has passed, the rate-limited inputs may not move at all (and an
  // input without a limit, +inf, gives no ∞·0)
  {
    auto s2 = s;
    s2.uRateMax[3] = qp::kInf;
    Mpc twice(q, s2);
    Quadrotor::Point y = q.manifold().identity();
    const Quadrotor::Input u1 = twice.step(y, 0.5, loopReference).u;
    const Quadrotor::Input u2 = twice.step(y, 0.5, loopReference).u;
    ASSERT_TRUE(u2.allFinite());
    EXPECT_EQ(u2.head<3>(), u1.head<3>());
  }
  // the safe command obeys it too: a solver with one iteration fails, the command stays in the box
  auto s1 = s;
  s1.solver.maxIterations = 1;
  s1.solver.kind = qp::SolverKind::ActiveSet;
  Mpc failing(q, s1);
  failing.setPreviousInput(Quadrotor::Input(9.81, 0, 0, 0));
  Quadrotor::Point far = q.manifold().identity();
  far.get<"p">() = Eigen::Vector3d(3, -2, 1);
  far.get<"R">() = Rotation::exp(Eigen::Vector3d(2.5, 0, 0));
  const auto& r = failing.step(far, 0.0, loopReference);
  const Quadrotor::Input jump = (r.u - Quadrotor::Input(9.81, 0, 0, 0)).cwiseAbs();
  for (int j = 0; j < 4; ++j) EXPECT_LE(jump[j], s.uRateMax[j] * 0.01 * (1 + 1e-9));
}

TEST(Constraints, SettingsAreValidated) {
  const Quadrotor q;
  auto s = settings(q, 8);
  s.constraints = {nullptr};
  EXPECT_THROW(Mpc(q, s), ConfigError);
  auto tilt = std::make_shared<models::TiltConstraint<Quadrotor>>(0.6, models::QuadrotorFrame{});
  tilt->l1 = -1.0;
  s.constraints = {tilt};
  EXPECT_THROW(Mpc(q, s), ConfigError);
  tilt->l1 = std::nan("");
  EXPECT_THROW(Mpc(q, s), ConfigError);
  tilt->l1 = 0.0;
  EXPECT_NO_THROW(Mpc(q, s));
  s.uRateMax[2] = 0.0;
  EXPECT_THROW(Mpc(q, s), ConfigError);
  s.uRateMax[2] = std::nan("");
  EXPECT_THROW(Mpc(q, s), ConfigError);
  s.uRateMax[2] = -1.0;
  EXPECT_THROW(Mpc(q, s), ConfigError);
}

TEST(Constraints, HardInfeasibleGivesTheSafeCommand) {
  const Quadrotor q;
  auto s = settings(q, 8);
  // a floor above the vehicle that no thrust can reach within one stage: hard and infeasible
  s.constraints = {std::make_shared<models::BoxGeofence<Quadrotor>>(
      Eigen::Vector3d(-kInfD(), -kInfD(), 5.0), Eigen::Vector3d::Constant(kInfD()))};
  Mpc mpc(q, s);
  const auto hover = [](double, Quadrotor::Point& x, Quadrotor::Input& u) {
    x = Quadrotor().manifold().identity();
    u = Quadrotor::Input(9.81, 0, 0, 0);
  };
  const auto& r = mpc.step(q.manifold().identity(), 0.0, hover);
  EXPECT_EQ(r.status, qp::Status::Infeasible) << r.message;
  EXPECT_TRUE(r.fallback);
  EXPECT_TRUE(r.u.allFinite());
  EXPECT_NEAR(r.u[0], 9.81, 1e-12);  // u^d_0 clipped to the bounds
}

TEST(Constraints, ConstrainedStepDoesNotAllocate) {
  const Quadrotor q;
  auto s = settings(q, 20);
  auto tilt = std::make_shared<models::TiltConstraint<Quadrotor>>(0.6, models::QuadrotorFrame{});
  tilt->l1 = 1e5;
  s.constraints = {tilt, std::make_shared<models::KeepOutConstraint<Quadrotor>>(
                             Eigen::Vector3d(0, 1, 0), 0.3, true, models::QuadrotorFrame{}, "c")};
  s.uRateMax = Quadrotor::Input::Constant(100.0);
  for (const auto about : {LinearizeAbout::Reference, LinearizeAbout::Plan}) {
    s.linearizeAbout = about;
    Mpc mpc(q, s);
    Quadrotor::Point x = q.manifold().identity();
    for (int i = 0; i < 10; ++i)
      x = discreteStep(q, x, mpc.step(x, 0.01 * i, loopReference).u, 0.01);
    const long before = g_allocations.load();
    for (int i = 10; i < 60; ++i)
      x = discreteStep(q, x, mpc.step(x, 0.01 * i, loopReference).u, 0.01);
    EXPECT_EQ(g_allocations.load() - before, 0) << (about == LinearizeAbout::Plan ? "plan" : "ref");
  }
}

}  // namespace
}  // namespace ommpc
