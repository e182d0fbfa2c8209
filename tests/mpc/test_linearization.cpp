// The linearized error system (Sec. IV-A): for small δx, δu the true one-step error
// (x ⊕ Δt f(x, u)) ⊟ x^d_{k+1} matches A δx + B δu + c to second order — halving δ divides the
// residual by about four — on every primitive, on products and on the quadrotor, with and
// without a reference defect.
#include <gtest/gtest.h>

#include <ommpc/manifold/manifold.hpp>
#include <ommpc/models/quadrotor.hpp>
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
                         const typename Sys::Input& duDir, double s) {
  StageLinearization<Sys> L;
  linearizeStage(sys, xd, ud, xdNext, dt, defect, L);
  const auto& M = sys.manifold();
  auto r = [&](double h) {
    const typename Sys::State::Tangent dx = h * dxDir;
    const typename Sys::Input du = h * duDir;
    const auto truth =
        M.boxminus(discreteStep(sys, M.boxplus(xd, dx), (ud + du).eval(), dt), xdNext);
    return (truth - (L.A * dx + L.B * du + L.c)).norm();
  };
  return {r(s), r(s / 2), r(s / 4)};
}

template <class Sys>
void expectSecondOrder(const Sys& sys, std::mt19937_64& rng, double dt, int samples) {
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
      const auto consistent = discreteStep(sys, xd, ud, dt);
      const auto defective = M.boxplus(consistent, off);  // a reference that misses the model
      for (const auto& [next, defect] : {std::pair{consistent, DefectHandling::Off},
                                         std::pair{consistent, DefectHandling::Exact},
                                         std::pair{defective, DefectHandling::Exact}}) {
        const auto r = residuals(sys, xd, ud, next, dt, defect, dxDir, duDir, 0.02);
        SCOPED_TRACE(::testing::Message()
                     << "sample " << i << " residuals " << r.r1 << " " << r.r2 << " " << r.r4);
        if (r.r1 < 1e-11) continue;  // locally linear: nothing to compare
        EXPECT_GT(r.r1 / r.r2, 3.0);
        EXPECT_LT(r.r1 / r.r2, 5.0);
        EXPECT_GT(r.r2 / r.r4, 3.3);
        EXPECT_LT(r.r2 / r.r4, 4.7);
        ++checked;
      }
      // Without the defect term the prediction misses a defective reference at first order.
      const auto r = residuals(sys, xd, ud, defective, dt, DefectHandling::Off, dxDir, duDir, 0.02);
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
