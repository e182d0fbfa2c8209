// Dense (independent) KKT check of both solvers on thousands of random MPC QPs, cold and warm.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "dense_kkt.hpp"
#include "ommpc/models/instances.hpp"  // links the library's 9x4 and 3x2 solvers
#include "ommpc/qp/qp.hpp"
#include "random_qp.hpp"

using namespace ommpc::qp;

namespace {

constexpr double kTol = 1e-8;

template <int NX, int NU>
void runFamily(SolverKind kind, int N, int count, const qptest::RandomQpOptions& base,
               std::uint64_t seed, int* activeTotal = nullptr) {
  std::mt19937_64 rng(seed);
  OcpQp<NX, NU> qp;
  qptest::RandomQpOptions o = base;
  o.N = N;
  SolverSettings st;
  st.kind = kind;
  Solver<NX, NU> solver(N, o.ng, st);
  Solution<NX, NU> sol(N, o.ng);
  int solved = 0, active = 0;
  for (int n = 0; n < count; ++n) {
    qptest::randomQp(qp, rng, o);
    const bool warm = (n % 2) == 1;  // odd: warm start from the previous solution
    if (!warm) solver.coldStart();
    const Status s = solver.solve(qp, sol);
    ASSERT_EQ(s, Status::Solved) << "qp " << n << " " << sol.info.message;
    ++solved;
    const qptest::DenseKkt r = qptest::DenseBuilder<NX, NU>::check(qp, sol);
    ASSERT_LE(r.stationarity, kTol) << "qp " << n;
    ASSERT_LE(r.primal, kTol) << "qp " << n;
    ASSERT_LE(r.dual, kTol) << "qp " << n;
    ASSERT_LE(r.complementarity, kTol) << "qp " << n;
    const KktResiduals rs = kktResiduals(qp, sol);
    ASSERT_LE(rs.max(), kTol) << "qp " << n;
    for (int k = 0; k < N; ++k)
      for (int i = 0; i < NU; ++i)
        if (sol.lam_lbu[k][i] > 1e-6 || sol.lam_ubu[k][i] > 1e-6) ++active;
    solver.warmStart(sol, 0);
  }
  EXPECT_EQ(solved, count);
  if (activeTotal) *activeTotal = active;
}

}  // namespace

TEST(QpKktRandom, QuadrotorSizeActiveSet) {
  int active = 0;
  runFamily<9, 4>(SolverKind::ActiveSet, 20, 600, {}, 1, &active);
  EXPECT_GT(active, 600 * 5);  // many active bounds
  qptest::RandomQpOptions dense;
  dense.diagonal = false;
  runFamily<9, 4>(SolverKind::ActiveSet, 12, 500, dense, 2);
}

TEST(QpKktRandom, QuadrotorSizeInteriorPoint) {
  runFamily<9, 4>(SolverKind::InteriorPoint, 20, 500, {}, 3);
  qptest::RandomQpOptions dense;
  dense.diagonal = false;
  runFamily<9, 4>(SolverKind::InteriorPoint, 12, 300, dense, 4);
}

TEST(QpKktRandom, GroundVehicleActiveSet) {
  int active = 0;
  runFamily<3, 2>(SolverKind::ActiveSet, 45, 600, {}, 5, &active);
  EXPECT_GT(active, 600 * 4) << "active bounds";
  qptest::RandomQpOptions dense;
  dense.diagonal = false;
  runFamily<3, 2>(SolverKind::ActiveSet, 45, 500, dense, 6);
}

TEST(QpKktRandom, GroundVehicleInteriorPoint) {
  runFamily<3, 2>(SolverKind::InteriorPoint, 45, 500, {}, 7);
  qptest::RandomQpOptions dense;
  dense.diagonal = false;
  runFamily<3, 2>(SolverKind::InteriorPoint, 45, 300, dense, 8);
}

// A_k and B_k with a fixed zero pattern (the solvers then skip the structural zeros in every
// product, detail::StagePattern); one stage in three QPs breaks the pattern.
TEST(QpKktRandom, SparseDynamicsBothSolvers) {
  qptest::RandomQpOptions sparse;
  sparse.zeroFraction = 0.7;
  runFamily<9, 4>(SolverKind::ActiveSet, 20, 400, sparse, 11);
  runFamily<9, 4>(SolverKind::InteriorPoint, 20, 200, sparse, 12);
  runFamily<3, 2>(SolverKind::ActiveSet, 45, 300, sparse, 13);
  sparse.diagonal = false;
  runFamily<9, 4>(SolverKind::ActiveSet, 12, 300, sparse, 14);
  runFamily<9, 4>(SolverKind::InteriorPoint, 12, 150, sparse, 15);
}

TEST(QpKktRandom, SparsityPatternDetection) {
  qptest::RandomQpOptions o;
  o.zeroFraction = 0.7;
  o.N = 10;
  std::mt19937_64 rng(21);
  OcpQp<9, 4> qp;
  int sparseSeen = 0;
  for (int n = 0; n < 50; ++n) {
    qptest::randomQp(qp, rng, o);
    detail::StagePattern<9, 4> p;
    p.detect(qp.A.data(), qp.B.data(), qp.N());
    // every nonzero of every stage is listed in its column, and nothing else
    int nnz = 0;
    const auto checkColumns = [&](const auto& M, const int* n, const int(*rows)[9], int cols,
                                  const char* name) {
      for (int j = 0; j < cols; ++j) {
        for (int i = 0; i < 9; ++i) {
          bool any = false;
          for (int k = 0; k < qp.N(); ++k) any = any || M[k](i, j) != 0.0;
          const bool listed = std::find(rows[j], rows[j] + n[j], i) != rows[j] + n[j];
          EXPECT_EQ(any, listed) << name << "(" << i << ", " << j << ")";
        }
        nnz += n[j];
      }
    };
    checkColumns(qp.A, p.nA, p.rowA, 9, "A");
    checkColumns(qp.B, p.nB, p.rowB, 4, "B");
    const bool expectSparse = nnz <= detail::StagePattern<9, 4>::kMaxFill * 9 * 13;
    EXPECT_EQ(p.sparse, expectSparse);
    sparseSeen += p.sparse;
  }
  EXPECT_GT(sparseSeen, 10);
  // a dense QP keeps the dense products
  qptest::randomQp(qp, rng, qptest::RandomQpOptions{});
  detail::StagePattern<9, 4> p;
  p.detect(qp.A.data(), qp.B.data(), qp.N());
  EXPECT_FALSE(p.sparse);
}
