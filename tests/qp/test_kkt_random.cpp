// Dense (independent) KKT check of both solvers on thousands of random MPC QPs, cold and warm.
#include <gtest/gtest.h>

#include <random>

#include "dense_kkt.hpp"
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
