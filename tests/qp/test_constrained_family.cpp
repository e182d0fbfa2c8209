// The constrained benchmark family (velocity-error boxes, attitude-error rows; shared/bench):
// every answer of the active set (augmented-Lagrangian outer loop over the Riccati active set)
// and of the interior point is checked against the independent dense reference
// (benchcases/dense_reference.hpp: condensed QP, dense equality-constrained solves, verified
// feasible with nonnegative multipliers), cold and warm, with the multipliers by the dense KKT
// check. `Solved` must mean the optimum: u_0 within 1e-6 of the reference.
#include <gtest/gtest.h>

#include "dense_kkt.hpp"
#include "dense_reference.hpp"
#include "ommpc/models/instances.hpp"  // links the library's 9x4 and 3x2 solvers
#include "ommpc/qp/qp.hpp"
#include "qp_family.hpp"

using namespace ommpc;
using qp::SolverKind;
using qp::Status;

namespace {

struct Tally {
  int solved = 0, infeasible = 0, stateActive = 0;
  int interiorPoint = 0;  ///< solved QPs whose answer came from the interior point (polished)
  double worst = 0.0;
};

Tally runFamily(SolverKind kind, int N, bool warm, int count) {
  bench::QpFamily fam(N, 20240601, true);
  bench::FamilyQp q;
  fam.setupQp(q);
  qp::SolverSettings st;
  st.kind = kind;
  qp::Solver<9, 4> solver(N, bench::QpFamily::kRows, st);
  qp::Solution<9, 4> sol(N, bench::QpFamily::kRows);
  bench::QpReference ref;
  Tally t;
  auto check = [&](int n) {
    const Status s = solver.solve(q, sol);
    const bench::DenseReferenceSolver<9, 4> dense(q);
    bench::DenseReference r = dense.solve(dense.stack(sol, N));
    if (!r.verified) r = dense.solve(Eigen::VectorXd::Zero(N * 4));
    if (s == Status::Infeasible) {
      ++t.infeasible;
      EXPECT_FALSE(r.verified) << "qp " << n
                               << ": reported infeasible, the dense reference solves it";
      return;
    }
    ASSERT_TRUE(r.verified) << "qp " << n << ": no dense reference (" << qp::toString(s) << ")";
    ASSERT_EQ(s, Status::Solved) << "qp " << n << ": " << sol.info.message << " on a feasible QP";
    ++t.solved;
    t.interiorPoint += sol.info.solver == SolverKind::InteriorPoint ? 1 : 0;
    const double dev = (sol.u[0] - r.u.head<4>()).cwiseAbs().maxCoeff();
    t.worst = std::max(t.worst, dev);
    ASSERT_LE(dev, 1e-6) << "qp " << n << ": Solved, but u_0 is not the optimum";
    const qptest::DenseKkt kkt = qptest::DenseBuilder<9, 4>::check(q, sol);
    ASSERT_LE(kkt.max(), 1e-8) << "qp " << n << " stat " << kkt.stationarity << " prim "
                               << kkt.primal << " dual " << kkt.dual << " comp "
                               << kkt.complementarity;
    bool act = false;
    for (int k = 1; k <= N; ++k)
      act = act || (sol.lam_lbx[k].array() > 1e-9).any() || (sol.lam_ubx[k].array() > 1e-9).any() ||
            (sol.lam_g[k].array() > 1e-9).any();
    t.stateActive += act ? 1 : 0;
  };
  int done = 0;
  while (done < count) {
    fam.drawCold(q, ref);
    solver.coldStart();
    if (!warm) {
      check(done++);
      continue;
    }
    solver.solve(q, sol);
    for (int s = 0; s < 100 && done < count; ++s) {
      fam.advanceWarm(q, ref, sol.x[1]);
      solver.warmStart(sol, 1);
      check(done++);
    }
  }
  return t;
}

}  // namespace

TEST(QpConstrainedFamily, ActiveSetColdN20) {
  const Tally t = runFamily(SolverKind::ActiveSet, 20, false, 400);
  EXPECT_EQ(t.solved, 400);
  EXPECT_GT(t.stateActive, 250);  // most optima touch a state bound or a row
}
TEST(QpConstrainedFamily, ActiveSetWarmN20) {
  const Tally t = runFamily(SolverKind::ActiveSet, 20, true, 400);
  EXPECT_GE(t.solved, 390);
  EXPECT_GT(t.stateActive, 60);
}
TEST(QpConstrainedFamily, ActiveSetColdAndWarmN8N40) {
  EXPECT_EQ(runFamily(SolverKind::ActiveSet, 8, false, 300).solved, 300);
  EXPECT_GE(runFamily(SolverKind::ActiveSet, 8, true, 300).solved, 295);
  const Tally t = runFamily(SolverKind::ActiveSet, 40, false, 120);
  EXPECT_EQ(t.solved, 120);
  EXPECT_GT(t.stateActive, 90);
}
TEST(QpConstrainedFamily, InteriorPointNeverWrongWhenSolved) {
  // The interior point may fail a QP (it says so) but a Solved answer is the optimum.
  for (bool warm : {false, true}) {
    const Tally t = runFamily(SolverKind::InteriorPoint, 20, warm, 200);
    EXPECT_GT(t.solved, 150);
  }
}
TEST(QpConstrainedFamily, InteriorPointColdN40PolishesItsNumericalFailures) {
  // Near the optimum the barrier Hessian of QP 89 of this sequence loses definiteness in floating
  // point; the active set, started from the last iterate, solves it exactly.
  const Tally t = runFamily(SolverKind::InteriorPoint, 40, false, 120);
  EXPECT_EQ(t.solved, 120);
  EXPECT_EQ(t.interiorPoint, 120);
}
TEST(QpConstrainedFamily, AutoRunsTheInteriorPointColdAndTheActiveSetWarm) {
  const Tally cold = runFamily(SolverKind::Auto, 20, false, 200);
  EXPECT_EQ(cold.solved, 200);
  EXPECT_EQ(cold.interiorPoint, 200);
  const Tally warm = runFamily(SolverKind::Auto, 20, true, 200);
  EXPECT_GE(warm.solved, 195);
  EXPECT_EQ(warm.interiorPoint, 0);
  const Tally shortCold = runFamily(SolverKind::Auto, 8, false, 100);  // below kAutoInteriorPointN
  EXPECT_EQ(shortCold.solved, 100);
  EXPECT_EQ(shortCold.interiorPoint, 0);
}
