#pragma once
/// \file system_suite.hpp
/// `SystemSuite<Case>`: the GoogleTest suite every system of the library passes, for yours too
/// (docs/adding-a-robot.md, "Check it"). A Case names the system and where to sample it:
///
///   struct MyCase {
///     using System = MySystem;
///     static System make() { return MySystem(...); }
///     // optional: static System::State::Point state(std::mt19937_64&);  (default: random)
///     // optional: static System::Input input(std::mt19937_64&);         (default: N(0, 1))
///     // optional: static constexpr double kDt = 0.02;                   (the step tested)
///   };
///   INSTANTIATE_TYPED_TEST_SUITE_P(Mine, SystemSuite, ::testing::Types<MyCase>);
///
/// The tests (20 samples each):
///  * JacobiansAgree: J_x, J_u by every method the system supports (analytic, automatic
///    differentiation) against central differences of f(x ⊞ δ, u), and against each other;
///  * LocalFlowAtZero: flowLocal(x, 0, u) = f(x, u) (when the system has flowLocal);
///  * LinearizationMatchesFiniteDifferences: the error-system A, B of linearizeStage for the
///    Euler and midpoint models against central differences of the discrete step in the chart;
///  * MidpointIsSecondOrder: the one-step error of the midpoint model against a fine
///    integration falls ~8× when Δt halves (Euler's ~4×);
///  * StepDoesNotAllocate: OnManifoldMpc<System>::step after setup makes no heap allocation
///    (needs ommpc/testing/count_allocations.hpp in one file of the test program; skipped
///    otherwise).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "ommpc/mpc/controller.hpp"
#include "ommpc/mpc/linearize.hpp"
#include "ommpc/system/jacobians.hpp"
#include "ommpc/testing/allocation_count.hpp"

namespace ommpc::testing {

template <class Case>
class SystemSuite : public ::testing::Test {
 public:
  using Sys = typename Case::System;
  using M = typename Sys::State;
  using Point = typename M::Point;
  using Input = typename Sys::Input;
  static constexpr int n = M::kDim, m = Sys::kInputDim;
  static constexpr int kSamples = 20;

  static double dt() {
    if constexpr (requires { Case::kDt; }) {
      return Case::kDt;
    } else {
      return 0.02;
    }
  }
  static Point state(const Sys& s, std::mt19937_64& rng) {
    if constexpr (requires { Case::state(rng); }) {
      return Case::state(rng);
    } else {
      return s.manifold().random(rng);
    }
  }
  static Input input(std::mt19937_64& rng) {
    if constexpr (requires { Case::input(rng); }) {
      return Case::input(rng);
    } else {
      std::normal_distribution<double> g(0.0, 1.0);
      Input u;
      for (int j = 0; j < m; ++j) u[j] = g(rng);
      return u;
    }
  }
  /// |a − b| relative to max(1, |b|).
  template <class A, class B>
  static double rel(const A& a, const B& b) {
    return (a - b).norm() / std::max(1.0, b.norm());
  }
  /// x_{k+1} by `subs` midpoint steps of Δt / subs: the reference for the order test.
  static Point fine(const Sys& s, const Point& x, const Input& u, double h, int subs) {
    Point y = x;
    for (int i = 0; i < subs; ++i) y = discreteStep(s, y, u, h / subs, Discretization::Midpoint);
    return y;
  }
};

TYPED_TEST_SUITE_P(SystemSuite);

TYPED_TEST_P(SystemSuite, JacobiansAgree) {
  using T = TestFixture;
  using Sys = typename T::Sys;
  const Sys s = TypeParam::make();
  std::mt19937_64 rng(11);
  for (int k = 0; k < T::kSamples; ++k) {
    const auto x = T::state(s, rng);
    const auto u = T::input(rng);
    FlowJacobianX<Sys> Jxn, Jx;
    FlowJacobianU<Sys> Jun, Ju;
    flowJacobians(s, x, u, Jxn, Jun, JacobianMethod::Numeric);
    ASSERT_TRUE(Jxn.allFinite() && Jun.allFinite()) << "sample " << k;
    const double tol = 1e-6;
    if constexpr (supportsJacobianMethod<Sys>(JacobianMethod::Analytic)) {
      flowJacobians(s, x, u, Jx, Ju, JacobianMethod::Analytic);
      EXPECT_LT(T::rel(Jx, Jxn), tol) << "analytic J_x, sample " << k << "\n"
                                      << Jx << "\n\n"
                                      << Jxn;
      EXPECT_LT(T::rel(Ju, Jun), tol) << "analytic J_u, sample " << k << "\n"
                                      << Ju << "\n\n"
                                      << Jun;
    }
    if constexpr (supportsJacobianMethod<Sys>(JacobianMethod::AutoDiff)) {
      FlowJacobianX<Sys> Jxa;
      FlowJacobianU<Sys> Jua;
      flowJacobians(s, x, u, Jxa, Jua, JacobianMethod::AutoDiff);
      EXPECT_LT(T::rel(Jxa, Jxn), tol) << "autodiff J_x, sample " << k;
      EXPECT_LT(T::rel(Jua, Jun), tol) << "autodiff J_u, sample " << k;
      if constexpr (supportsJacobianMethod<Sys>(JacobianMethod::Analytic)) {
        EXPECT_LT(T::rel(Jxa, Jx), 1e-9) << "analytic vs autodiff J_x, sample " << k;
        EXPECT_LT(T::rel(Jua, Ju), 1e-9) << "analytic vs autodiff J_u, sample " << k;
      }
    }
  }
}

TYPED_TEST_P(SystemSuite, LocalFlowAtZero) {
  using T = TestFixture;
  using Sys = typename T::Sys;
  if constexpr (!HasLocalFlow<Sys>) {
    GTEST_SKIP() << "the system has no flowLocal";
  } else {
    const Sys s = TypeParam::make();
    std::mt19937_64 rng(12);
    for (int k = 0; k < T::kSamples; ++k) {
      const auto x = T::state(s, rng);
      const auto u = T::input(rng);
      const Eigen::Matrix<double, T::n, 1> zero = Eigen::Matrix<double, T::n, 1>::Zero();
      const typename Sys::State::Flow fl = s.template flowLocal<double>(x, zero, u);
      EXPECT_LT(T::rel(fl, s.flow(x, u)), 1e-12) << "sample " << k;
    }
  }
}

TYPED_TEST_P(SystemSuite, LinearizationMatchesFiniteDifferences) {
  using T = TestFixture;
  using Sys = typename T::Sys;
  const Sys s = TypeParam::make();
  const auto& M = s.manifold();
  std::mt19937_64 rng(13);
  const double dt = T::dt();
  for (const Discretization scheme : {Discretization::Euler, Discretization::Midpoint}) {
    for (int k = 0; k < T::kSamples; ++k) {
      const auto x = T::state(s, rng);
      const auto u = T::input(rng);
      const auto y = discreteStep(s, x, u, dt, scheme);
      StageLinearization<Sys> L;
      linearizeStage(s, x, u, y, dt, DefectHandling::Exact, L, JacobianMethod::Best, scheme);
      EXPECT_LT(L.c.norm(), 1e-12) << "the defect of the model's own step";
      Eigen::Matrix<double, T::n, T::n> A;
      Eigen::Matrix<double, T::n, T::m> B;
      const double h = 1e-6;
      for (int j = 0; j < T::n; ++j) {
        typename Sys::State::Tangent e = Sys::State::Tangent::Zero();
        e[j] = h;
        const auto yp = discreteStep(s, M.boxplus(x, e), u, dt, scheme);
        const auto ym = discreteStep(s, M.boxplus(x, (-e).eval()), u, dt, scheme);
        A.col(j) = (M.boxminus(yp, y) - M.boxminus(ym, y)) / (2 * h);
      }
      for (int j = 0; j < T::m; ++j) {
        const double hu = h * std::max(1.0, std::abs(u[j]));
        typename Sys::Input up = u, um = u;
        up[j] += hu;
        um[j] -= hu;
        B.col(j) = (M.boxminus(discreteStep(s, x, up, dt, scheme), y) -
                    M.boxminus(discreteStep(s, x, um, dt, scheme), y)) /
                   (2 * hu);
      }
      const char* name = scheme == Discretization::Euler ? "euler" : "midpoint";
      EXPECT_LT(T::rel(L.A, A), 1e-6) << name << " A, sample " << k << "\n" << L.A << "\n\n" << A;
      EXPECT_LT(T::rel(L.B, B), 1e-6) << name << " B, sample " << k << "\n" << L.B << "\n\n" << B;
    }
  }
}

TYPED_TEST_P(SystemSuite, MidpointIsSecondOrder) {
  using T = TestFixture;
  using Sys = typename T::Sys;
  const Sys s = TypeParam::make();
  const auto& M = s.manifold();
  std::mt19937_64 rng(14);
  const double dt = T::dt();
  int tested = 0;
  for (int k = 0; k < T::kSamples; ++k) {
    const auto x = T::state(s, rng);
    const auto u = T::input(rng);
    double err[2][2];  // [scheme][Δt, Δt/2]
    for (int half = 0; half < 2; ++half) {
      const double h = half ? dt / 2 : dt;
      const auto ref = T::fine(s, x, u, h, 512);
      err[0][half] = M.boxminus(discreteStep(s, x, u, h, Discretization::Euler), ref).norm();
      err[1][half] = M.boxminus(discreteStep(s, x, u, h, Discretization::Midpoint), ref).norm();
    }
    // A flow the scheme integrates exactly (a linear system for the midpoint rule) has
    // round-off error only: nothing to measure the order on.
    if (err[1][0] > 1e-11) {
      ++tested;
      EXPECT_GT(err[1][0] / err[1][1], 6.0)
          << "midpoint: error " << err[1][0] << " at dt, " << err[1][1] << " at dt/2, sample " << k;
    }
    if (err[0][0] > 1e-11) {
      EXPECT_GT(err[0][0] / err[0][1], 3.0)
          << "euler: error " << err[0][0] << " at dt, " << err[0][1] << " at dt/2, sample " << k;
    }
  }
  this->RecordProperty("order_samples", tested);
}

TYPED_TEST_P(SystemSuite, StepDoesNotAllocate) {
  using T = TestFixture;
  using Sys = typename T::Sys;
  {
    const long before = allocationCount.load();
    auto* probe = new volatile int(1);
    delete probe;
    if (allocationCount.load() == before)
      GTEST_SKIP() << "include ommpc/testing/count_allocations.hpp in one file of the test "
                      "program to count allocations";
  }
  const Sys s = TypeParam::make();
  std::mt19937_64 rng(15);
  const auto xd = T::state(s, rng);
  const auto ud = T::input(rng);
  typename OnManifoldMpc<Sys>::Settings set;
  set.horizon = 10;
  set.dt = T::dt();
  set.discretization = Discretization::Midpoint;
  OnManifoldMpc<Sys> mpc(s, set);
  const auto ref = [&](double t, typename T::Point& x, typename T::Input& u) {
    x = xd;
    u = ud;
    (void)t;
  };
  typename Sys::State::Tangent d = Sys::State::Tangent::Constant(1e-3);
  const auto x0 = s.manifold().boxplus(xd, d);
  mpc.step(x0, 0.0, ref);
  const long before = allocationCount.load();
  for (int k = 1; k <= 3; ++k) mpc.step(x0, k * set.dt, ref);
  EXPECT_EQ(allocationCount.load() - before, 0);
}

REGISTER_TYPED_TEST_SUITE_P(SystemSuite, JacobiansAgree, LocalFlowAtZero,
                            LinearizationMatchesFiniteDifferences, MidpointIsSecondOrder,
                            StepDoesNotAllocate);

}  // namespace ommpc::testing
