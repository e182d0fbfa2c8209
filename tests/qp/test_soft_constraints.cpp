// Soft state bounds and rows (L1 + L2 slack penalties) in the active set: checked against the
// independent dense reference with explicit slack variables, the exact-penalty property, and a
// hard-infeasible QP that turns into the least violation.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "dense_reference.hpp"
#include "ommpc/models/instances.hpp"  // links the library's 9x4 and 3x2 solvers
#include "ommpc/qp/qp.hpp"
#include "qp_family.hpp"
#include "random_qp.hpp"

using namespace ommpc;
using qp::SolverKind;
using qp::Status;

namespace {

void softenAll(bench::FamilyQp& q, double z, double Z) {
  for (int k = 1; k <= q.N(); ++k) {
    q.zx[k].setConstant(z);
    q.Zx[k].setConstant(Z);
    q.zg[k].setConstant(z);
    q.Zg[k].setConstant(Z);
  }
  q.structure.hasSoftConstraints = true;
}

double maxViolation(const bench::FamilyQp& q, const qp::Solution<9, 4>& s) {
  double v = 0.0;
  for (int k = 1; k <= q.N(); ++k) {
    v = std::max(v, (q.lbx[k] - s.x[k]).maxCoeff());
    v = std::max(v, (s.x[k] - q.ubx[k]).maxCoeff());
    for (int i = 0; i < q.ng[k]; ++i) v = std::max(v, q.C[k].row(i).dot(s.x[k]) - q.d[k][i]);
  }
  return v;
}

}  // namespace

TEST(QpSoftConstraints, ExactPenaltyOnTheConstrainedFamily) {
  // z above every multiplier of the hard problem: the soft optimum is the hard one (s = 0).
  // z far below them: the constraints give way where they were active.
  const int N = 20;
  bench::QpFamily fam(N, 7, true);
  bench::FamilyQp hard, soft;
  fam.setupQp(hard);
  bench::QpReference ref;
  qp::Solver<9, 4> sh(N, 4), ss(N, 4);
  qp::Solution<9, 4> a(N, 4), b(N, 4);
  int active = 0, gaveWay = 0;
  for (int n = 0; n < 60; ++n) {
    fam.drawCold(hard, ref);
    ASSERT_EQ(sh.solve(hard, a), Status::Solved) << a.info.message;
    double ymax = 0.0;
    for (int k = 1; k <= N; ++k)
      ymax =
          std::max({ymax, a.lam_lbx[k].maxCoeff(), a.lam_ubx[k].maxCoeff(), a.lam_g[k].maxCoeff()});
    soft = hard;
    softenAll(soft, 10.0 * ymax + 1.0, 0.0);
    ASSERT_EQ(ss.solve(soft, b), Status::Solved) << b.info.message;
    EXPECT_LE((a.u[0] - b.u[0]).cwiseAbs().maxCoeff(), 1e-6) << "qp " << n;
    EXPECT_LE(maxViolation(soft, b), 1e-8) << "qp " << n;
    if (ymax > 1e-6) {
      ++active;
      softenAll(soft, 1e-3 * ymax, 0.0);
      ASSERT_EQ(ss.solve(soft, b), Status::Solved) << b.info.message;
      gaveWay += maxViolation(soft, b) > 1e-6 ? 1 : 0;
    }
  }
  EXPECT_GT(active, 30);
  EXPECT_EQ(gaveWay, active);
}

TEST(QpSoftConstraints, MatchTheDenseReferenceWithSlacks) {
  // L1 + L2 on random QPs with state bounds and rows, some soft, some hard; cold and warm.
  std::mt19937_64 rng(5);
  qptest::RandomQpOptions o;
  o.N = 8;
  o.stateBounds = true;
  o.ng = 2;
  o.x0Scale = 1.2;  // violations likely
  qp::OcpQp<3, 2> q;
  qp::Solver<3, 2> solver(o.N, o.ng);
  qp::Solution<3, 2> sol(o.N, o.ng);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  int checked = 0, violated = 0, hardInfeasible = 0, certified = 0, undecided = 0;
  qp::SolverSettings ist;
  ist.kind = SolverKind::InteriorPoint;
  qp::Solver<3, 2> ipm(o.N, o.ng, ist);
  qp::Solution<3, 2> hs(o.N, o.ng);
  for (int n = 0; n < 200; ++n) {
    qptest::randomQp(q, rng, o);
    for (int k = 1; k <= o.N; ++k) {
      for (int i = 0; i < 3; ++i) {
        if (ud(rng) < 0.9) {
          q.zx[k][i] = 2.0 * ud(rng);
          q.Zx[k][i] = 0.1 + 5.0 * ud(rng);
        }
      }
      for (int i = 0; i < o.ng; ++i) {
        q.zg[k][i] = ud(rng) < 0.8 ? ud(rng) : 0.0;
        q.Zg[k][i] = q.zg[k][i] > 0.0 ? 1.0 + ud(rng) : 0.0;
      }
    }
    q.detectStructure();
    ASSERT_TRUE(q.structure.hasSoftConstraints);
    if (n % 2 == 0) solver.coldStart();
    const Status s = solver.solve(q, sol);
    const bench::DenseReferenceSolver<3, 2> dense(q);
    bench::DenseReference r = dense.solve(dense.stack(sol, o.N));
    if (!r.verified) r = dense.solve(Eigen::VectorXd::Zero(o.N * 2));
    // Only the hard rows can make it infeasible: the interior point on the hard rows alone.
    qp::OcpQp<3, 2> h = q;
    for (int k = 1; k <= o.N; ++k) {
      for (int i = 0; i < 3; ++i) {
        if (h.zx[k][i] > 0.0 || h.Zx[k][i] > 0.0) h.lbx[k][i] = -qp::kInf, h.ubx[k][i] = qp::kInf;
      }
      for (int i = 0; i < o.ng; ++i)
        if (h.zg[k][i] > 0.0 || h.Zg[k][i] > 0.0) h.d[k][i] = 1e9;
      h.zx[k].setZero();
      h.Zx[k].setZero();
      h.zg[k].setZero();
      h.Zg[k].setZero();
    }
    h.detectStructure();
    const Status hst = ipm.solve(h, hs);
    if (hst != Status::Solved && hst != Status::Infeasible) {  // a near-degenerate hard part
      ++undecided;
      EXPECT_FALSE(s == Status::Solved && !r.verified) << "qp " << n;
      continue;
    }
    if (hst == Status::Infeasible) {
      ++hardInfeasible;
      EXPECT_FALSE(r.verified) << "qp " << n;
      EXPECT_NE(s, Status::Solved) << "qp " << n;
      // With soft rows present the multipliers of the hard rows alone do not always form the
      // certificate: MaxIterations then, never Solved.
      certified += s == Status::Infeasible ? 1 : 0;
      continue;
    }
    ASSERT_TRUE(r.verified) << "qp " << n << " " << qp::toString(s) << " " << sol.info.message
                            << " it " << sol.info.iterations << " ref it " << r.iterations;
    ASSERT_EQ(s, Status::Solved) << "qp " << n << ": " << sol.info.message;
    const Eigen::VectorXd u = dense.stack(sol, o.N);
    EXPECT_LE((u - r.u).cwiseAbs().maxCoeff(), 1e-6) << "qp " << n;
    for (int k = 1; k <= o.N; ++k)
      violated += ((sol.x[k] - q.ubx[k]).array() > 1e-6).count() +
                  ((q.lbx[k] - sol.x[k]).array() > 1e-6).count();
    ++checked;
    solver.warmStart(sol, 1);
  }
  EXPECT_GT(checked, 120);
  EXPECT_GT(violated, 50);  // the soft rows did give way
  EXPECT_LE(undecided, 5);
  std::printf("checked %d, hard part infeasible %d (certified %d), undecided %d\n", checked,
              hardInfeasible, certified, undecided);
}

TEST(QpSoftConstraints, HardInfeasibleBecomesLeastViolation) {
  // x_{k+1} = x_k + u_k, |u| <= 0.1, x0 = 5: x_1 <= 1 cannot hold. Soft, it is violated by the
  // least amount the inputs allow (x_1 = 4.9) and the multiplier is z + Z s.
  const int N = 10;
  qp::OcpQp<2, 1> q(N);
  for (int k = 0; k <= N; ++k) q.Q[k].setIdentity();
  for (int k = 0; k < N; ++k) {
    q.A[k].setIdentity();
    q.B[k] << 1.0, 0.5;
    q.R[k].setConstant(1.0);
    q.lbu[k].setConstant(-0.1);
    q.ubu[k].setConstant(0.1);
  }
  q.x0 << 5.0, 0.0;
  q.ubx[1][0] = 1.0;
  q.detectStructure();
  qp::Solver<2, 1> solver(N);
  qp::Solution<2, 1> sol(N);
  EXPECT_EQ(solver.solve(q, sol), Status::Infeasible);
  q.zx[1][0] = 100.0;
  q.Zx[1][0] = 10.0;
  q.detectStructure();
  ASSERT_EQ(solver.solve(q, sol), Status::Solved) << sol.info.message;
  EXPECT_NEAR(sol.x[1][0], 4.9, 1e-9);
  EXPECT_NEAR(sol.lam_ubx[1][0], 100.0 + 10.0 * 3.9, 1e-6);
  // The interior point does not take soft constraints, and says so.
  qp::SolverSettings st;
  st.kind = SolverKind::InteriorPoint;
  qp::Solver<2, 1> ipm(N, 0, st);
  EXPECT_EQ(ipm.solve(q, sol), Status::InvalidInput);
  EXPECT_NE(std::string(sol.info.message).find("soft"), std::string::npos);
  // Negative weights are rejected.
  q.zx[1][0] = -1.0;
  EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput);
}
