// The linearized error system (Sec. IV-A): for small δx, δu the true one-step error
// (x ⊕ Δt f(x, u)) ⊟ x^d_{k+1} matches A δx + B δu + c to second order — halving δ divides the
// residual by about four — on every primitive, on products and on the quadrotor, with and
// without a reference defect.
#include <gtest/gtest.h>

#include <ommpc/manifold/manifold.hpp>
#include <ommpc/models/quadrotor.hpp>
#include <ommpc/models/quadrotor_rate_loop.hpp>
#include <ommpc/mpc/linearize.hpp>
#include <random>

namespace ommpc {
namespace {

// A nonlinear test system on any manifold: f = W sin(ambient(x)) + B u + C (u∘u).
template <class M, int NU = 2>
struct AmbientSystem {
  using State = M;
  static constexpr int kInputDim = NU;
  using Input = Eigen::Matrix<double, NU, 1>;
  M man;
  Eigen::Matrix<double, M::kFlowDim, M::kAmbientDim> W;
  Eigen::Matrix<double, M::kFlowDim, NU> B, C;
  explicit AmbientSystem(M m, std::mt19937_64& rng) : man(std::move(m)) {
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < W.size(); ++i) W.data()[i] = n(rng);
    for (int i = 0; i < B.size(); ++i) B.data()[i] = n(rng);
    for (int i = 0; i < C.size(); ++i) C.data()[i] = 0.3 * n(rng);
  }
  const M& manifold() const { return man; }
  typename M::Flow flow(const typename M::Point& x, const Input& u) const {
    return W * man.ambient(x).array().sin().matrix() + B * u + C * u.cwiseProduct(u);
  }
};

template <class Sys>
struct Residuals {
  double r1, r2, r4;  // at s, s/2, s/4
};

template <class Sys>
Residuals<Sys> residuals(const Sys& sys, const typename Sys::State::Point& xd,
                         const typename Sys::Input& ud, const typename Sys::State::Point& xdNext,
                         double dt, DefectHandling defect,
                         const typename Sys::State::Tangent& dxDir,
                         const typename Sys::Input& duDir, double s,
                         Discretization scheme = Discretization::Euler) {
  StageLinearization<Sys> L;
  linearizeStage(sys, xd, ud, xdNext, dt, defect, L, JacobianMethod::Best, scheme);
  const auto& M = sys.manifold();
  auto r = [&](double h) {
    const typename Sys::State::Tangent dx = h * dxDir;
    const typename Sys::Input du = h * duDir;
    const auto truth =
        M.boxminus(discreteStep(sys, M.boxplus(xd, dx), (ud + du).eval(), dt, scheme), xdNext);
    return (truth - (L.A * dx + L.B * du + L.c)).norm();
  };
  return {r(s), r(s / 2), r(s / 4)};
}

template <class Sys>
void expectSecondOrder(const Sys& sys, std::mt19937_64& rng, double dt, int samples,
                       Discretization scheme = Discretization::Euler) {
  const auto& M = sys.manifold();
  std::normal_distribution<double> n(0.0, 1.0);
  int checked = 0;
  for (int i = 0; i < samples; ++i) {
    try {
      const auto xd = M.random(rng);
      typename Sys::Input ud;
      for (int j = 0; j < ud.size(); ++j) ud[j] = n(rng);
      typename Sys::State::Tangent dxDir(M.dim()), off(M.dim());
      for (int j = 0; j < M.dim(); ++j) {
        dxDir[j] = n(rng);
        off[j] = 0.05 * n(rng);
      }
      typename Sys::Input duDir;
      for (int j = 0; j < duDir.size(); ++j) duDir[j] = n(rng);
      const auto consistent = discreteStep(sys, xd, ud, dt, scheme);
      const auto defective = M.boxplus(consistent, off);  // a reference that misses the model
      for (const auto& [next, defect] : {std::pair{consistent, DefectHandling::Off},
                                         std::pair{consistent, DefectHandling::Exact},
                                         std::pair{defective, DefectHandling::Exact}}) {
        const auto r = residuals(sys, xd, ud, next, dt, defect, dxDir, duDir, 0.02, scheme);
        SCOPED_TRACE(::testing::Message()
                     << "sample " << i << " residuals " << r.r1 << " " << r.r2 << " " << r.r4);
        if (r.r1 < 1e-11) continue;  // locally linear: nothing to compare
        // r(h) = a h² + b h³: the coarsest pair may carry some of the cubic term (up to ~5.3
        // with clang's floating point); the finer pair below pins the order down.
        EXPECT_GT(r.r1 / r.r2, 3.0);
        EXPECT_LT(r.r1 / r.r2, 6.0);
        EXPECT_GT(r.r2 / r.r4, 3.3);
        EXPECT_LT(r.r2 / r.r4, 4.7);
        ++checked;
      }
      // Without the defect term the prediction misses a defective reference at first order.
      const auto r =
          residuals(sys, xd, ud, defective, dt, DefectHandling::Off, dxDir, duDir, 0.02, scheme);
      EXPECT_GT(r.r4, 0.5 * off.norm() * 0.01) << "the defect should be visible";
    } catch (const DomainError&) {
      // a surface sample whose step left the domain; draw another
    }
  }
  EXPECT_GT(checked, samples);  // most samples exercised all three cases
}

Eigen::AlignedBox2d box(double r) {
  return Eigen::AlignedBox2d(Eigen::Vector2d(-r, -r), Eigen::Vector2d(r, r));
}

TEST(Linearization, SecondOrderOnEveryPrimitive) {
  std::mt19937_64 rng(21);
  expectSecondOrder(AmbientSystem<R3>(R3(), rng), rng, 0.05, 100);
  expectSecondOrder(AmbientSystem<SO2>(SO2(), rng), rng, 0.05, 100);
  expectSecondOrder(AmbientSystem<SO3>(SO3(), rng), rng, 0.05, 100);
  expectSecondOrder(AmbientSystem<S2>(S2(), rng), rng, 0.05, 100);
  expectSecondOrder(AmbientSystem<Surface>(Surface(makeHillsSurface(1.5, 6.0, 9.0, box(30))), rng),
                    rng, 0.05, 100);
}

TEST(Linearization, SecondOrderOnProducts) {
  std::mt19937_64 rng(22);
  using Ugv = Product<Named<"p", Surface>, Named<"yaw", SO2>>;
  expectSecondOrder(
      AmbientSystem<Ugv>(Ugv(Surface(makeHillsSurface(1.0, 8.0, 8.0, box(30))), SO2()), rng), rng,
      0.05, 100);
  using Pendulum = Product<Named<"q", S2>, Named<"w", R3>>;
  expectSecondOrder(AmbientSystem<Pendulum, 3>(Pendulum(), rng), rng, 0.05, 100);
}

TEST(Linearization, SecondOrderOnTheQuadrotor) {
  std::mt19937_64 rng(23);
  for (auto frame : {models::FrameConvention::EnuFlu, models::FrameConvention::NedFrd}) {
    models::QuadrotorParams p;
    p.frame = frame;
    expectSecondOrder(models::Quadrotor(p), rng, 0.01, 200);
  }
}

TEST(Linearization, MidpointSecondOrderOnPrimitivesProductsAndQuadrotors) {
  // The midpoint step's F_x, F_u (chain rule through the half step) predict its one-step error
  // to second order, like the paper's first-order step.
  std::mt19937_64 rng(25);
  const auto mid = Discretization::Midpoint;
  expectSecondOrder(AmbientSystem<SO3>(SO3(), rng), rng, 0.05, 100, mid);
  expectSecondOrder(AmbientSystem<S2>(S2(), rng), rng, 0.05, 100, mid);
  expectSecondOrder(AmbientSystem<Surface>(Surface(makeHillsSurface(1.5, 6.0, 9.0, box(30))), rng),
                    rng, 0.05, 100, mid);
  using Pendulum = Product<Named<"q", S2>, Named<"w", R3>>;
  expectSecondOrder(AmbientSystem<Pendulum, 3>(Pendulum(), rng), rng, 0.05, 100, mid);
  expectSecondOrder(models::Quadrotor(), rng, 0.01, 200, mid);
  const models::QuadrotorRateLoop lagged(models::Quadrotor(), models::RateLoopParams{0.03, 0.02});
  expectSecondOrder(lagged, rng, 0.01, 200, mid);
  expectSecondOrder(lagged, rng, 0.01, 200, Discretization::Euler);
}

TEST(Linearization, MidpointJacobiansMatchFiniteDifferencesOfTheStep) {
  // The mean-flow Jacobians of the midpoint rule against central differences of
  // (x ⊞ δ) ↦ f̄(x ⊞ δ, u) and u ↦ f̄(x, u).
  const models::QuadrotorRateLoop sys(models::Quadrotor(), models::RateLoopParams{0.03, 0.02});
  std::mt19937_64 rng(26);
  const auto& M = sys.manifold();
  for (int i = 0; i < 20; ++i) {
    const auto x = M.random(rng);
    const models::QuadrotorRateLoop::Input u(12.0, 2.0, -3.0, 1.0);
    const double dt = 0.01;
    models::QuadrotorRateLoop::Flow f;
    FlowJacobianX<models::QuadrotorRateLoop> Jx;
    FlowJacobianU<models::QuadrotorRateLoop> Ju;
    meanFlowAndJacobians(sys, x, u, dt, Discretization::Midpoint, f, Jx, Ju);
    EXPECT_LT((f - meanFlow(sys, x, u, dt, Discretization::Midpoint)).norm(), 1e-12);
    const double h = 1e-6;
    for (int j = 0; j < 13; ++j) {
      Eigen::Matrix<double, 13, 1> e = Eigen::Matrix<double, 13, 1>::Zero();
      e[j] = h;
      const Eigen::Matrix<double, 13, 1> d =
          (meanFlow(sys, M.boxplus(x, e), u, dt, Discretization::Midpoint) -
                      meanFlow(sys, M.boxplus(x, (-e).eval()), u, dt, Discretization::Midpoint)) /
                     (2 * h);
      EXPECT_LT((d - Jx.col(j)).norm(), 1e-6 * (1.0 + Jx.col(j).norm())) << "column " << j;
    }
    for (int j = 0; j < 4; ++j) {
      models::QuadrotorRateLoop::Input e = models::QuadrotorRateLoop::Input::Zero();
      e[j] = h;
      const Eigen::Matrix<double, 13, 1> d =
          (meanFlow(sys, x, (u + e).eval(), dt, Discretization::Midpoint) -
                      meanFlow(sys, x, (u - e).eval(), dt, Discretization::Midpoint)) /
                     (2 * h);
      EXPECT_LT((d - Ju.col(j)).norm(), 1e-6 * (1.0 + Ju.col(j).norm())) << "input " << j;
    }
  }
}

TEST(Linearization, MidpointStepIsSecondOrderAccurate) {
  // Local error against a fine integration: Euler O(Δt²) (halving Δt divides it by ~4), the
  // midpoint rule O(Δt³) (by ~8), on a flipping quadrotor state.
  const models::Quadrotor q;
  const auto& M = q.manifold();
  const models::Quadrotor::Point x0(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(2, -1, 0.5),
                                    Rotation::exp(Eigen::Vector3d(0.3, 2.0, -0.4)));
  const models::Quadrotor::Input u(25.0, 6.0, -4.0, 2.0);
  auto fine = [&](double T) {
    auto x = x0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) x = discreteStep(q, x, u, T / n, Discretization::Midpoint);
    return x;
  };
  auto err = [&](double T, Discretization s) {
    return M.boxminus(discreteStep(q, x0, u, T, s), fine(T)).norm();
  };
  for (const double T : {0.02, 0.01}) {
    const double e1 = err(T, Discretization::Euler), e2 = err(T / 2, Discretization::Euler);
    const double m1 = err(T, Discretization::Midpoint), m2 = err(T / 2, Discretization::Midpoint);
    EXPECT_GT(e1 / e2, 3.5);
    EXPECT_LT(e1 / e2, 4.5);
    EXPECT_GT(m1 / m2, 7.0);
    EXPECT_LT(m1 / m2, 9.0);
    EXPECT_LT(m1, 0.2 * e1);
  }
}

TEST(Linearization, ConsistentReferenceHasNoDefectAndPaperMatrices) {
  // Along a reference that satisfies the model, Exact equals Off and A = G_x + Δt G_f J_x.
  const models::Quadrotor q;
  std::mt19937_64 rng(24);
  const double dt = 0.01;
  const auto xd = q.manifold().random(rng);
  const models::Quadrotor::Input ud(15.0, 3.0, -2.0, 5.0);
  const auto next = discreteStep(q, xd, ud, dt);
  StageLinearization<models::Quadrotor> a, b;
  linearizeStage(q, xd, ud, next, dt, DefectHandling::Exact, a);
  linearizeStage(q, xd, ud, next, dt, DefectHandling::Off, b);
  EXPECT_LT(a.c.norm(), 1e-14);
  EXPECT_LT((a.A - b.A).norm(), 1e-12);
  FlowJacobianX<models::Quadrotor> Jx;
  FlowJacobianU<models::Quadrotor> Ju;
  q.flowJacobians(xd, ud, Jx, Ju);
  const auto v = (dt * q.flow(xd, ud)).eval();
  const Eigen::Matrix<double, 9, 9> Fx = q.manifold().Gx(xd, v) + dt * q.manifold().Gf(xd, v) * Jx;
  const Eigen::Matrix<double, 9, 4> Fu = dt * q.manifold().Gf(xd, v) * Ju;
  EXPECT_LT((b.A - Fx).norm(), 1e-13);
  EXPECT_LT((b.B - Fu).norm(), 1e-13);
}

}  // namespace
}  // namespace ommpc
