// State bounds and general constraints (dense KKT check), infeasibility: the interior point and
// the active set (augmented-Lagrangian outer loop), each on the same QPs.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <random>

#include "dense_kkt.hpp"
#include "ommpc/models/instances.hpp"  // links the library's 9x4 and 3x2 solvers
#include "ommpc/qp/qp.hpp"
#include "random_qp.hpp"

using namespace ommpc::qp;

namespace {

template <int NX, int NU>
void checkFamily(const qptest::RandomQpOptions& o, int count, std::uint64_t seed, int minSolved,
                 SolverKind kind) {
  std::mt19937_64 rng(seed);
  OcpQp<NX, NU> qp;
  SolverSettings st;
  st.kind = kind;
  Solver<NX, NU> solver(o.N, o.ng, st);
  Solution<NX, NU> sol(o.N, o.ng);
  int solved = 0, activeState = 0;
  int notSolved[5] = {0, 0, 0, 0, 0};
  for (int n = 0; n < count; ++n) {
    qptest::randomQp(qp, rng, o);
    const Status s = solver.solve(qp, sol);
    EXPECT_EQ(sol.info.solver, kind);
    if (s != Status::Solved) {  // random data: some instances are infeasible
      EXPECT_NE(s, Status::InvalidInput) << sol.info.message;
      ++notSolved[static_cast<int>(s)];
      continue;
    }
    ++solved;
    const qptest::DenseKkt r = qptest::DenseBuilder<NX, NU>::check(qp, sol);
    ASSERT_LE(r.max(), 1e-8) << "qp " << n << " stat " << r.stationarity << " prim " << r.primal
                             << " dual " << r.dual << " comp " << r.complementarity;
    for (int k = 1; k <= o.N; ++k)
      activeState +=
          (sol.lam_lbx[k].array() > 1e-6).count() + (sol.lam_ubx[k].array() > 1e-6).count();
    for (int k = 0; k <= o.N; ++k)
      for (int i = 0; i < qp.ng[k]; ++i) activeState += sol.lam_g[k][i] > 1e-6 ? 1 : 0;
  }
  EXPECT_GE(solved, minSolved) << "maxit " << notSolved[1] << " infeasible " << notSolved[2]
                               << " numerical " << notSolved[3];
  std::printf("solved %d / %d (maxit %d, infeasible %d, numerical %d), active %d\n", solved, count,
              notSolved[1], notSolved[2], notSolved[3], activeState);
  EXPECT_GT(activeState, count);  // the extra constraints matter
}

}  // namespace

TEST(QpIpmConstraints, StateBoundsQuadrotorSize) {
  qptest::RandomQpOptions o;
  o.N = 15;
  o.stateBounds = true;
  o.x0Scale = 0.6;
  for (SolverKind kind : {SolverKind::InteriorPoint, SolverKind::ActiveSet})
    checkFamily<9, 4>(o, 150, 21, 100, kind);
}

TEST(QpIpmConstraints, GeneralConstraintsGroundVehicle) {
  qptest::RandomQpOptions o;
  o.N = 45;
  o.ng = 2;
  o.x0Scale = 0.3;
  o.diagonal = false;
  for (SolverKind kind : {SolverKind::InteriorPoint, SolverKind::ActiveSet})
    checkFamily<3, 2>(o, 150, 22, 100, kind);
}

TEST(QpIpmConstraints, MixedConstraintsQuadrotorSize) {
  qptest::RandomQpOptions o;
  o.N = 10;
  o.ng = 3;
  o.stateBounds = true;
  o.x0Scale = 0.3;
  for (SolverKind kind : {SolverKind::InteriorPoint, SolverKind::ActiveSet})
    checkFamily<9, 4>(o, 100, 23, 60, kind);
}

TEST(QpIpmConstraints, InfeasibleStateBoundsReported) {
  // x_{k+1} = x_k + u_k with |u| <= 0.1 from x0 = 5 cannot reach x_1 <= 1.
  for (int N : {3, 20, 100}) {
    OcpQp<2, 1> qp(N);
    for (int k = 0; k <= N; ++k) qp.Q[k].setIdentity();
    for (int k = 0; k < N; ++k) {
      qp.A[k].setIdentity();
      qp.B[k] << 1.0, 0.5;
      qp.R[k].setConstant(1.0);
      qp.lbu[k].setConstant(-0.1);
      qp.ubu[k].setConstant(0.1);
    }
    qp.x0 << 5.0, 0.0;
    qp.ubx[1][0] = 1.0;
    qp.detectStructure();
    for (SolverKind kind : {SolverKind::InteriorPoint, SolverKind::ActiveSet}) {
      SolverSettings st;
      st.kind = kind;
      Solver<2, 1> solver(N, 0, st);
      Solution<2, 1> sol(N);
      const auto t0 = std::chrono::steady_clock::now();
      const Status s = solver.solve(qp, sol);
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      EXPECT_EQ(s, Status::Infeasible) << toString(kind) << " N " << N << " " << sol.info.message
                                       << " it " << sol.info.iterations;
      EXPECT_LT(sol.info.iterations, 60);
      EXPECT_LT(secs, 0.5);
      EXPECT_TRUE(sol.x[1].allFinite() && sol.u[0].allFinite());
    }
  }
}

TEST(QpIpmConstraints, InfeasibleGeneralConstraintReported) {
  const int N = 10;
  OcpQp<3, 2> qp(N, 1);
  for (int k = 0; k <= N; ++k) qp.Q[k].setIdentity();
  for (int k = 0; k < N; ++k) {
    qp.A[k].setIdentity();
    qp.B[k].setIdentity();
    qp.R[k].setIdentity();
  }
  // u_3[0] <= -1 and u_3[0] >= 1
  qp.ng[3] = 1;
  qp.D[3](0, 0) = 1.0;
  qp.d[3][0] = -1.0;
  qp.lbu[3][0] = 1.0;
  qp.detectStructure();
  for (SolverKind kind : {SolverKind::InteriorPoint, SolverKind::ActiveSet}) {
    SolverSettings st;
    st.kind = kind;
    Solver<3, 2> solver(N, 1, st);
    Solution<3, 2> sol(N, 1);
    EXPECT_EQ(solver.solve(qp, sol), Status::Infeasible) << toString(kind) << sol.info.message;
  }
}
