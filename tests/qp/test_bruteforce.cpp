// Primal solutions agree with a brute-force dense solve (enumeration of all active sets of the
// dense QP) on small problems.
#include <gtest/gtest.h>

#include <random>

#include "dense_kkt.hpp"
#include "ommpc/qp/qp.hpp"
#include "random_qp.hpp"

using namespace ommpc::qp;

namespace {

// Enumerates every subset of inequality rows as the active set, solves the equality
// constrained dense KKT system and keeps the feasible point with nonnegative multipliers
// (unique for a strictly convex QP).  Returns false if none found.
bool bruteForce(const qptest::DenseQp& d, Eigen::VectorXd& zOut) {
  const int m = static_cast<int>(d.G.rows());
  const int ne = static_cast<int>(d.E.rows());
  const int nz = d.nz;
  bool found = false;
  double best = 0;
  for (long mask = 0; mask < (1L << m); ++mask) {
    std::vector<int> act;
    for (int i = 0; i < m; ++i)
      if (mask & (1L << i)) act.push_back(i);
    const int na = static_cast<int>(act.size());
    const int n = nz + ne + na;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
    K.topLeftCorner(nz, nz) = d.H;
    K.block(0, nz, nz, ne) = d.E.transpose();
    K.block(nz, 0, ne, nz) = d.E;
    rhs.head(nz) = -d.g;
    rhs.segment(nz, ne) = -d.e;
    for (int j = 0; j < na; ++j) {
      K.block(0, nz + ne + j, nz, 1) = d.G.row(act[j]).transpose();
      K.block(nz + ne + j, 0, 1, nz) = d.G.row(act[j]);
      rhs[nz + ne + j] = d.h[act[j]];
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (lu.rank() < n) continue;
    const Eigen::VectorXd sol = lu.solve(K.size() ? rhs : rhs);
    const Eigen::VectorXd z = sol.head(nz);
    bool ok = true;
    for (int j = 0; j < na && ok; ++j) ok = sol[nz + ne + j] >= -1e-9;
    for (int i = 0; i < m && ok; ++i) ok = d.G.row(i).dot(z) <= d.h[i] + 1e-9;
    if (!ok) continue;
    const double f = 0.5 * z.dot(d.H * z) + d.g.dot(z);
    if (!found || f < best) {
      found = true;
      best = f;
      zOut = z;
    }
  }
  return found;
}

void compare(SolverKind kind, bool stateBounds, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  int checked = 0;
  for (int n = 0; n < 60; ++n) {
    qptest::RandomQpOptions o;
    o.N = 1 + n % 4;
    o.diagonal = (n % 3) != 0;
    o.boundScale = 0.4;
    o.stateBounds = stateBounds;
    o.x0Scale = stateBounds ? 0.5 : 1.0;
    OcpQp<2, 1> qp;
    qptest::randomQp(qp, rng, o);
    if (stateBounds) {  // keep the enumeration small: bounds on x[0] only
      for (int k = 1; k <= o.N; ++k) {
        qp.lbx[k][1] = -kInf;
        qp.ubx[k][1] = kInf;
      }
      qp.detectStructure();
    }
    const qptest::DenseQp d = qptest::DenseBuilder<2, 1>::build(qp);
    Eigen::VectorXd zRef;
    const bool feasible = bruteForce(d, zRef);
    SolverSettings st;
    st.kind = kind;
    Solver<2, 1> solver(o.N, 0, st);
    Solution<2, 1> sol(o.N);
    const Status s = solver.solve(qp, sol);
    if (!feasible) {
      EXPECT_NE(s, Status::Solved) << "qp " << n;
      continue;
    }
    ASSERT_EQ(s, Status::Solved) << "qp " << n << ": " << sol.info.message;
    const Eigen::VectorXd z = qptest::DenseBuilder<2, 1>::stackPrimal(sol);
    EXPECT_LE((z - zRef).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, zRef.cwiseAbs().maxCoeff()))
        << "qp " << n;
    ++checked;
  }
  EXPECT_GE(checked, 40);
}

}  // namespace

TEST(QpBruteForce, ActiveSetInputBounds) {
  compare(SolverKind::ActiveSet, false, 11);
}
TEST(QpBruteForce, InteriorPointInputBounds) {
  compare(SolverKind::InteriorPoint, false, 12);
}
TEST(QpBruteForce, InteriorPointStateBounds) {
  compare(SolverKind::InteriorPoint, true, 13);
}
TEST(QpBruteForce, ActiveSetStateBounds) {  // the augmented-Lagrangian outer loop
  compare(SolverKind::ActiveSet, true, 13);
}
