// The iterated linearization of the on-manifold MPC (SqpSettings, LinearizeAbout::Plan): on a
// linear system one iteration is the exact optimum (against a dense least-squares solve); an
// iteration from a converged plan changes nothing; iterations do not increase the merit, whose
// value is the documented nonlinear cost of the returned plan (recomputed here from its own
// rollout); every iterate is a rollout of the model on the manifold; the time budget and the
// settings are honoured; a step does not allocate; and a quadrotor started exactly inverted
// recovers to hover.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <memory>
#include <ommpc/models/instances.hpp>
#include <ommpc/models/quadrotor.hpp>
#include <ommpc/models/quadrotor_constraints.hpp>
#include <random>

#include "support/count_allocations.hpp"
#include "support/quadrotor_settings.hpp"

namespace ommpc {
namespace {

using models::Quadrotor;
using Mpc = OnManifoldMpc<Quadrotor>;
constexpr double kPi = 3.14159265358979323846;

// A linear system on R^4: ẋ = A x + B u + w.
struct LinearSystem {
  using State = Rn<4>;
  using Point = State::Point;
  static constexpr int kInputDim = 2;
  using Input = Eigen::Vector2d;
  using Flow = State::Flow;
  Eigen::Matrix4d A;
  Eigen::Matrix<double, 4, 2> B;
  Eigen::Vector4d w;
  State M{};
  const State& manifold() const { return M; }
  Flow flow(const Point& x, const Input& u) const { return A * x + B * u + w; }
  void flowJacobians(const Point&, const Input&, Eigen::Matrix4d& Jx,
                     Eigen::Matrix<double, 4, 2>& Ju) const {
    Jx = A;
    Ju = B;
  }
};

// The exact optimum of Σ_{k≤N} ‖x_k − x^d_k‖²_{Q_k} + Σ_{k<N} ‖u_k − u^d_k‖²_R over the inputs,
// x_{k+1} = Φ x_k + Γ u_k + γ (one Euler step of the linear system), by a dense solve.
std::vector<Eigen::Vector2d> denseOptimum(const LinearSystem& s, double dt, int N,
                                          const Eigen::Vector4d& x0,
                                          const std::vector<Eigen::Vector4d>& xd,
                                          const std::vector<Eigen::Vector2d>& ud,
                                          const Eigen::Matrix4d& Q, const Eigen::Matrix4d& P,
                                          const Eigen::Matrix2d& R) {
  const Eigen::Matrix4d Phi = Eigen::Matrix4d::Identity() + dt * s.A;
  const Eigen::Matrix<double, 4, 2> Gam = dt * s.B;
  const Eigen::Vector4d gam = dt * s.w;
  // x_k = a_k + G_k U
  const int nu = 2 * N;
  std::vector<Eigen::Vector4d> a(N + 1);
  std::vector<Eigen::MatrixXd> G(N + 1, Eigen::MatrixXd::Zero(4, nu));
  a[0] = x0;
  for (int k = 0; k < N; ++k) {
    a[k + 1] = Phi * a[k] + gam;
    G[k + 1] = Phi * G[k];
    G[k + 1].middleCols(2 * k, 2) += Gam;
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nu, nu);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(nu);
  for (int k = 0; k <= N; ++k) {
    const Eigen::Matrix4d& W = k == N ? P : Q;
    H += G[k].transpose() * W * G[k];
    g += G[k].transpose() * W * (a[k] - xd[k]);
    if (k < N) {
      H.block(2 * k, 2 * k, 2, 2) += R;
      g.segment(2 * k, 2) -= R * ud[k];
    }
  }
  const Eigen::VectorXd U = H.ldlt().solve(-g);
  std::vector<Eigen::Vector2d> u(N);
  for (int k = 0; k < N; ++k) u[k] = U.segment(2 * k, 2);
  return u;
}

TEST(Sqp, OneIterationIsTheExactOptimumOnALinearSystem) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 10; ++trial) {
    LinearSystem s;
    for (int i = 0; i < 16; ++i) s.A(i / 4, i % 4) = 0.5 * g(rng);
    for (int i = 0; i < 8; ++i) s.B(i / 2, i % 2) = g(rng);
    for (int i = 0; i < 4; ++i) s.w[i] = g(rng);
    OnManifoldMpc<LinearSystem>::Settings st;
    st.horizon = 12;
    st.dt = 0.05;
    Eigen::Matrix4d L = Eigen::Matrix4d::Random();
    st.Q = L * L.transpose() + Eigen::Matrix4d::Identity();
    st.P = 3.0 * st.Q;
    st.R = Eigen::Vector2d(0.5, 2.0).asDiagonal();
    st.linearizeAbout = LinearizeAbout::Plan;
    st.sqp.maxIterations = 1;
    OnManifoldMpc<LinearSystem> mpc(s, st);
    std::vector<Eigen::Vector4d> xd(13);
    std::vector<Eigen::Vector2d> ud(12);
    for (auto& v : xd) v = Eigen::Vector4d::Random();
    for (auto& v : ud) v = Eigen::Vector2d::Random();
    const Eigen::Vector4d x0 = 2.0 * Eigen::Vector4d::Random();
    // the first step (linearized along the reference) and a second (about the shifted plan, a
    // poor guess for a new window): each one QP, each the exact optimum
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1)
        for (auto& v : xd) v += Eigen::Vector4d::Random();
      const auto& r = mpc.step(x0, xd, ud);
      ASSERT_EQ(r.status, qp::Status::Solved) << r.message;
      EXPECT_EQ(r.sqpIterations, 1);
      // pass 0 about the reference (x_0 = x ⊟ x^d_0), pass 1 about the rolled-out plan (x_0 = 0)
      if (pass == 0) {
        EXPECT_GT(mpc.lastQp().x0.norm(), 0.1);
      } else {
        EXPECT_LE(mpc.lastQp().x0.norm(), 1e-12);
      }
      const auto u = denseOptimum(s, st.dt, 12, x0, xd, ud, st.Q, st.P, st.R);
      for (int k = 0; k < 12; ++k)
        EXPECT_LE((r.plan[k] - u[k]).lpNorm<Eigen::Infinity>(), 1e-7 * (1.0 + u[k].norm()))
            << "trial " << trial << " pass " << pass << " stage " << k;
    }
  }
}

void hover(double, Quadrotor::Point& x, Quadrotor::Input& u) {
  x = Quadrotor().manifold().identity();
  u = Quadrotor::Input(9.81, 0.0, 0.0, 0.0);
}

// A loop about world x in 2 s, radius 1 m (the thrust axis turns through 360°).
void loop(double t, Quadrotor::Point& x, Quadrotor::Input& u) {
  const double w = kPi, a = w * t;
  x = Quadrotor().manifold().identity();
  x.get<"p">() = Eigen::Vector3d(0.0, std::sin(a), 1.0 - std::cos(a));
  x.get<"v">() = Eigen::Vector3d(0.0, w * std::cos(a), w * std::sin(a));
  x.get<"R">() = Rotation::exp(Eigen::Vector3d(a, 0.0, 0.0));
  u = Quadrotor::Input(9.81 + w * w, w, 0.0, 0.0);
}

Mpc::Settings sqpSettings(const Quadrotor& q, int K, int N = 20) {
  Mpc::Settings s = testing::paperQuadrotorSettings(q, N);
  s.linearizeAbout = LinearizeAbout::Plan;
  s.sqp.maxIterations = K;
  return s;
}

Quadrotor::Point randomState(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> g;
  const Quadrotor q;
  auto x = q.manifold().random(rng);  // attitude uniform on SO(3)
  x.get<"p">() = scale * Eigen::Vector3d(g(rng), g(rng), g(rng));
  x.get<"v">() = 2.0 * scale * Eigen::Vector3d(g(rng), g(rng), g(rng));
  return x;
}

// The documented merit of a plan, from this test's own rollout (no hard rows here).
double meritOf(const Mpc& mpc, const Quadrotor::Point& x0, const std::vector<Quadrotor::Input>& u,
               double t0, void (*ref)(double, Quadrotor::Point&, Quadrotor::Input&)) {
  const auto& s = mpc.settings();
  const auto& M = mpc.system().manifold();
  Quadrotor::Point x = x0, xd;
  Quadrotor::Input ud;
  double phi = 0.0;
  for (int k = 0; k <= s.horizon; ++k) {
    ref(t0 + k * s.dt, xd, ud);
    const Eigen::Matrix<double, 9, 1> e = M.boxminus(x, xd);
    phi += e.dot((k == s.horizon ? s.P : s.Q) * e);
    if (k == s.horizon) break;
    phi += (u[k] - ud).dot(s.R * (u[k] - ud));
    x = discreteStep(mpc.system(), x, u[k], s.dt, s.discretization);
  }
  return phi;
}

TEST(Sqp, IterationsDoNotIncreaseTheMeritAndStayOnTheManifold) {
  const Quadrotor q;
  std::mt19937_64 rng(11);
  int improved = 0;
  for (int trial = 0; trial < 30; ++trial) {
    auto* ref = trial % 2 ? &loop : &hover;
    auto s = sqpSettings(q, 8);
    s.sqp.tolerance = 0.0;
    // a third of the trials with a soft tilt cone (its L1/L2 price in the merit, no μ)
    const bool soft = trial % 3 == 2;
    if (soft) {
      auto tilt =
          std::make_shared<models::TiltConstraint<Quadrotor>>(0.8, models::QuadrotorFrame{});
      tilt->l1 = 1e3;
      tilt->l2 = 10.0;
      s.constraints = {tilt};
    }
    Mpc mpc(q, s);
    const auto x = randomState(rng, 0.5);
    // two steps: the first starts from the reference, the second from the shifted plan
    for (const double t0 : {0.0, 0.01}) {
      const auto& r = mpc.step(x, t0, ref);
      ASSERT_EQ(r.status, qp::Status::Solved) << r.message;
      ASSERT_GE(r.meritCount, 2) << "trial " << trial;
      ASSERT_LE(r.sqpIterations, 8);
      // merit[0]: after the step from the reference (first step), the shifted plan's rollout
      // (second step); every later entry an accepted Armijo step or the same iterate
      for (int i = 0; i + 1 < r.meritCount; ++i)
        EXPECT_LE(r.merit[i + 1], r.merit[i] * (1.0 + 1e-12)) << "trial " << trial << " i " << i;
      if (t0 > 0.0) {
        EXPECT_TRUE(std::isfinite(r.merit[0]));
        improved += r.merit[r.meritCount - 1] < 0.99 * r.merit[0];
      }
      // the merit is the nonlinear cost of the returned plan, and the prediction its rollout
      if (!soft) {
        EXPECT_NEAR(meritOf(mpc, x, r.plan, t0, ref), r.merit[r.meritCount - 1],
                    1e-9 * (1.0 + r.merit[r.meritCount - 1]));
      }
      EXPECT_LE(q.manifold().boxminus(r.predicted[0], x).norm(), 1e-12);
      for (int k = 0; k <= s.horizon; ++k) {
        EXPECT_NO_THROW(q.manifold().validate(r.predicted[k]));
        const Eigen::Matrix3d Rk = r.predicted[k].get<"R">().matrix();
        EXPECT_LE((Rk.transpose() * Rk - Eigen::Matrix3d::Identity()).norm(), 1e-12);
        if (k < s.horizon) {
          const auto next =
              discreteStep(q, r.predicted[k], r.plan[k], s.dt, Discretization::Midpoint);
          EXPECT_LE(q.manifold().boxminus(next, r.predicted[k + 1]).norm(), 1e-12);
        }
      }
    }
  }
  // iterating from the shifted plan of a far start does improve it
  EXPECT_GE(improved, 10);
}

TEST(Sqp, AnIterationFromAConvergedPlanChangesNothing) {
  const Quadrotor q;
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 6; ++trial) {
    auto s = sqpSettings(q, 300);
    s.sqp.tolerance = 1e-6;
    Mpc mpc(q, s);
    const auto x = randomState(rng, 0.3);
    auto* ref = trial % 2 ? &loop : &hover;
    const auto r1 = mpc.step(x, 0.0, ref);  // a copy: the next step overwrites the result
    ASSERT_EQ(r1.status, qp::Status::Solved);
    ASSERT_LT(r1.sqpIterations, 300) << "did not converge, trial " << trial;
    // the same window again (no time elapsed): the shifted plan is the converged plan, so the
    // QP's step about it is ~0 (a fixed point, not a stalled line search) and the plan stays
    // (within the convergence tolerance: a step of 1e-6 may still be taken, and round-off
    // differs between builds)
    const auto& r2 = mpc.step(x, 0.0, ref);
    ASSERT_EQ(r2.status, qp::Status::Solved);
    EXPECT_LE(r2.sqpIterations, 3);
    for (int k = 0; k < s.horizon; ++k) {
      EXPECT_LE(mpc.lastSolution().u[k].lpNorm<Eigen::Infinity>(), 1e-5) << "stage " << k;
      EXPECT_LE((r2.plan[k] - r1.plan[k]).lpNorm<Eigen::Infinity>(), 1e-5) << "stage " << k;
    }
    EXPECT_NEAR(r2.merit[0], r1.merit[r1.meritCount - 1], 1e-9 * (1.0 + r2.merit[0]));
  }
}

TEST(Sqp, MoreIterationsTrackAFarStartBetter) {
  // the nonlinear cost of the first plan from a 120° tilt, 1, 3 and 10 iterations
  const Quadrotor q;
  auto x = q.manifold().identity();
  x.get<"R">() = Rotation::exp(Eigen::Vector3d(2.1, 0.0, 0.0));
  x.get<"v">() = Eigen::Vector3d(1.0, -2.0, 0.5);
  double prev = std::numeric_limits<double>::infinity();
  for (const int K : {1, 3, 10}) {
    auto s = sqpSettings(q, K);
    s.sqp.tolerance = 0.0;
    Mpc mpc(q, s);
    const auto& r = mpc.step(x, 0.0, hover);
    ASSERT_EQ(r.status, qp::Status::Solved);
    EXPECT_EQ(r.sqpIterations, K);
    const double phi = meritOf(mpc, x, r.plan, 0.0, hover);
    EXPECT_LT(phi, prev) << "K = " << K;
    prev = phi;
  }
}

TEST(Sqp, TimeBudgetStopsTheIterations) {
  const Quadrotor q;
  auto s = sqpSettings(q, 50);
  s.sqp.tolerance = 0.0;
  s.sqp.timeBudget = 1e-9;  // spent by the first iteration
  Mpc mpc(q, s);
  auto x = q.manifold().identity();
  x.get<"R">() = Rotation::exp(Eigen::Vector3d(0.0, 1.5, 0.0));
  const auto& r = mpc.step(x, 0.0, hover);
  EXPECT_EQ(r.status, qp::Status::Solved);
  EXPECT_EQ(r.sqpIterations, 1);
  // a budget of an hour lets all ten run
  s.sqp.maxIterations = 10;
  s.sqp.timeBudget = 3600.0;
  Mpc roomy(q, s);
  EXPECT_EQ(roomy.step(x, 0.0, hover).sqpIterations, 10);
}

TEST(Sqp, SettingsAreValidated) {
  const Quadrotor q;
  const auto bad = [&](auto edit) {
    auto s = sqpSettings(q, 3);
    edit(s);
    EXPECT_THROW(Mpc(q, s), ConfigError);
  };
  bad([](Mpc::Settings& s) { s.sqp.maxIterations = 0; });
  bad([](Mpc::Settings& s) { s.sqp.maxIterations = 1001; });
  bad([](Mpc::Settings& s) { s.sqp.timeBudget = 0.0; });
  bad([](Mpc::Settings& s) { s.sqp.timeBudget = std::nan(""); });
  bad([](Mpc::Settings& s) { s.sqp.tolerance = -1.0; });
  bad([](Mpc::Settings& s) { s.sqp.tolerance = std::nan(""); });
  bad([](Mpc::Settings& s) { s.sqp.meritPenalty = 0.0; });
  bad([](Mpc::Settings& s) { s.sqp.meritPenalty = std::numeric_limits<double>::infinity(); });
  EXPECT_NO_THROW(Mpc(q, sqpSettings(q, 1000)));
}

TEST(Sqp, AConstrainedSqpStepDoesNotAllocate) {
  const Quadrotor q;
  auto s = sqpSettings(q, 3);
  s.sqp.tolerance = 0.0;
  auto tilt = std::make_shared<models::TiltConstraint<Quadrotor>>(0.6, models::QuadrotorFrame{});
  tilt->l1 = 1e5;
  // a hard pillar 5 cm beside the loop's side at y = 1 (its row near active there)
  s.constraints = {tilt,
                   std::make_shared<models::KeepOutConstraint<Quadrotor>>(
                       Eigen::Vector3d(0.35, 1, 0), 0.3, true, models::QuadrotorFrame{}, "c")};
  s.uRateMax = Quadrotor::Input::Constant(100.0);
  Mpc mpc(q, s);
  Quadrotor::Point x = q.manifold().identity();
  for (int i = 0; i < 10; ++i) x = discreteStep(q, x, mpc.step(x, 0.01 * i, loop).u, 0.01);
  const long before = g_allocations.load();
  int iterations = 0, solved = 0;
  for (int i = 10; i < 60; ++i) {
    const auto& r = mpc.step(x, 0.01 * i, loop);
    iterations += r.sqpIterations;
    solved += r.status == qp::Status::Solved;
    x = discreteStep(q, x, r.u, 0.01);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(solved, 50);
  EXPECT_GT(iterations, 100);  // iterated (fewer than 3 where the line search stopped them)
}

// Exactly inverted at rest, 3 m above the target: the SQP controller turns the vehicle over and
// settles at the hover target (the model as the plant, control and prediction at 10 ms).
TEST(Sqp, RecoversFromAnExactlyInvertedStart) {
  const Quadrotor q;
  auto s = sqpSettings(q, 5, 40);
  Mpc mpc(q, s);
  auto x = q.manifold().identity();
  x.get<"p">() = Eigen::Vector3d(0.0, 0.0, 0.0);
  x.get<"R">() = Rotation::exp(Eigen::Vector3d(kPi, 0.0, 0.0));
  const auto target = [](double, Quadrotor::Point& xd, Quadrotor::Input& ud) {
    xd = Quadrotor().manifold().identity();
    xd.get<"p">() = Eigen::Vector3d(0.0, 0.0, 3.0);
    ud = Quadrotor::Input(9.81, 0.0, 0.0, 0.0);
  };
  int failures = 0;
  for (int i = 0; i < 500; ++i) {
    const auto& r = mpc.step(x, 0.01 * i, target);
    failures += r.status != qp::Status::Solved;
    ASSERT_TRUE(r.u.allFinite());
    x = discreteStep(q, x, r.u, 0.01, Discretization::Midpoint);
  }
  EXPECT_EQ(failures, 0);
  EXPECT_LT((x.get<"p">() - Eigen::Vector3d(0, 0, 3)).norm(), 0.1);
  EXPECT_LT(x.get<"v">().norm(), 0.2);
  EXPECT_LT(x.get<"R">().log().norm(), 0.05);
}

}  // namespace
}  // namespace ommpc
