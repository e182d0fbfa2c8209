// Invalid input: InvalidInput with a message, never a crash or NaN in the solution.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "ommpc/models/instances.hpp"  // links the library's 9x4 and 3x2 solvers
#include "ommpc/qp/qp.hpp"
#include "random_qp.hpp"

using namespace ommpc::qp;

namespace {

void expectInvalid(const OcpQp<3, 2>& qp, SolverKind kind) {
  SolverSettings st;
  st.kind = kind;
  Solver<3, 2> solver(qp.N(), qp.ngMax(), st);
  Solution<3, 2> sol(qp.N(), qp.ngMax());
  const Status s = solver.solve(qp, sol);
  EXPECT_EQ(s, Status::InvalidInput) << toString(kind);
  EXPECT_EQ(sol.info.status, Status::InvalidInput);
  ASSERT_NE(sol.info.message, nullptr);
  EXPECT_GT(std::strlen(sol.info.message), 5u);
  for (const auto& u : sol.u) EXPECT_TRUE(u.allFinite());
  EXPECT_STREQ(toString(s), "InvalidInput");
}

OcpQp<3, 2> base(int ng = 1) {
  std::mt19937_64 rng(51);
  qptest::RandomQpOptions o;
  o.N = 6;
  o.ng = ng;
  o.x0Scale = 0.2;
  OcpQp<3, 2> qp;
  qptest::randomQp(qp, rng, o);
  return qp;
}

}  // namespace

TEST(QpInvalid, Nan) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (SolverKind kind : {SolverKind::ActiveSet, SolverKind::InteriorPoint}) {
    auto q = base(0);
    q.A[2](1, 1) = nan;
    expectInvalid(q, kind);
    q = base(0);
    q.x0[0] = nan;
    expectInvalid(q, kind);
    q = base(0);
    q.R[0](0, 0) = std::numeric_limits<double>::infinity();
    expectInvalid(q, kind);
    q = base(0);
    q.lbu[1][0] = nan;
    expectInvalid(q, kind);
    q = base(1);
    q.C[2](0, 1) = nan;
    expectInvalid(q, kind);
  }
}

// The active-set solver learns whether A_k, B_k are finite from the sums |A_k| it forms for the
// sparsity pattern; the message must still name the data, wherever the bad entry sits.
TEST(QpInvalid, MessageNamesTheData) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (SolverKind kind : {SolverKind::ActiveSet, SolverKind::InteriorPoint}) {
    SolverSettings st;
    st.kind = kind;
    auto q = base(0);
    Solver<3, 2> solver(q.N(), 0, st);
    Solution<3, 2> sol(q.N(), 0);
    for (int k : {0, 5}) {
      q = base(0);
      q.A[k](2, 0) = nan;
      EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput);
      EXPECT_NE(std::strstr(sol.info.message, "A_k"), nullptr) << sol.info.message;
      q = base(0);
      q.B[k](1, 1) = -inf;
      EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput);
      EXPECT_NE(std::strstr(sol.info.message, "B_k"), nullptr) << sol.info.message;
      q = base(0);
      q.Q[k](1, 1) = inf;
      EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput);
      EXPECT_NE(std::strstr(sol.info.message, "Q_k"), nullptr) << sol.info.message;
      q = base(0);
      q.structure.hasAffine = true;
      q.c[k][0] = nan;
      EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput);
      EXPECT_NE(std::strstr(sol.info.message, "c_k"), nullptr) << sol.info.message;
    }
    // An off-diagonal NaN of Q counts when Q is not flagged diagonal, and is ignored (like every
    // off-diagonal entry) when it is.
    q = base(0);
    q.Q[2](0, 1) = q.Q[2](1, 0) = 0.1;
    q.detectStructure();
    ASSERT_FALSE(q.structure.diagonalQ);
    EXPECT_EQ(solver.solve(q, sol), Status::Solved) << sol.info.message;
    q.Q[2](0, 1) = nan;
    EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput);
    EXPECT_NE(std::strstr(sol.info.message, "Q_k"), nullptr) << sol.info.message;
    q = base(0);
    ASSERT_TRUE(q.structure.diagonalQ);
    q.R[3](1, 0) = nan;
    q.structure.diagonalR = true;
    EXPECT_EQ(solver.solve(q, sol), Status::Solved) << sol.info.message;
    for (const auto& u : sol.u) EXPECT_TRUE(u.allFinite());
    // Finite entries whose sum over the stages overflows are data, not an error.
    q = base(0);
    q.A[1](0, 0) = 1.5e308;
    q.A[2](0, 0) = 1.5e308;
    const Status s = solver.solve(q, sol);
    EXPECT_NE(s, Status::InvalidInput) << sol.info.message;
    for (const auto& u : sol.u) EXPECT_TRUE(u.allFinite());
  }
}

TEST(QpInvalid, BoundsCrossed) {
  for (SolverKind kind : {SolverKind::ActiveSet, SolverKind::InteriorPoint}) {
    auto q = base(0);
    q.lbu[3][1] = 1.0;
    q.ubu[3][1] = 0.5;
    expectInvalid(q, kind);
    q = base(0);
    q.lbx[2][0] = 2.0;
    q.ubx[2][0] = -2.0;
    q.structure.hasStateBounds = true;
    expectInvalid(q, kind);
    q = base(0);
    q.lbu[0][0] = kInf;
    q.ubu[0][0] = kInf;
    expectInvalid(q, kind);
  }
}

TEST(QpInvalid, DimensionsAndSetup) {
  // A horizon mismatch is a programming error: ConfigError naming both horizons (it is checked
  // whatever validateInput says; see test_hostile.cpp).
  auto q = base(0);
  Solver<3, 2> solver(q.N() + 1);
  Solution<3, 2> sol(q.N() + 1);
  EXPECT_THROW(solver.solve(q, sol), ommpc::ConfigError);
  auto q2 = base(1);
  q2.ng[1] = 5;  // > ngMax
  expectInvalid(q2, SolverKind::InteriorPoint);
}

TEST(QpInvalid, StatusStrings) {
  EXPECT_STREQ(toString(Status::Solved), "Solved");
  EXPECT_STREQ(toString(Status::MaxIterations), "MaxIterations");
  EXPECT_STREQ(toString(Status::Infeasible), "Infeasible");
  EXPECT_STREQ(toString(Status::NumericalFailure), "NumericalFailure");
  EXPECT_STREQ(toString(SolverKind::ActiveSet), "ActiveSet");
}

TEST(QpInvalid, ActiveSetRejectsStateBoundsButFacadeAddsTheOuterLoop) {
  auto q = base(0);
  q.ubx[2][0] = 10.0;
  q.structure.hasStateBounds = true;
  ActiveSetSolver<3, 2> as(q.N());
  Solution<3, 2> sol(q.N());
  EXPECT_EQ(as.solve(q, sol), Status::InvalidInput);
  SolverSettings st;
  st.kind = SolverKind::ActiveSet;
  Solver<3, 2> solver(q.N(), 0, st);
  EXPECT_EQ(solver.solve(q, sol), Status::Solved);
  EXPECT_EQ(sol.info.solver, SolverKind::ActiveSet);  // the augmented-Lagrangian outer loop
}
