// No heap allocation in solve()/warmStart() after setup (global operator new counting).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "ommpc/models/instances.hpp"  // links the library's 9x4 and 3x2 solvers
#include "ommpc/qp/qp.hpp"
#include "random_qp.hpp"

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#include "support/count_allocations.hpp"

using namespace ommpc::qp;

namespace {

template <int NX, int NU>
void noAlloc(SolverKind kind, qptest::RandomQpOptions o) {
  std::mt19937_64 rng(41);
  std::vector<OcpQp<NX, NU>> qps(6);
  for (auto& q : qps) qptest::randomQp(q, rng, o);
  SolverSettings st;
  st.kind = kind;
  Solver<NX, NU> solver(o.N, o.ng, st);
  Solution<NX, NU> sol(o.N, o.ng);
  const long before = g_allocations.load();
  int solved = 0;
  for (int rep = 0; rep < 3; ++rep) {
    for (auto& q : qps) {
      solved += solver.solve(q, sol) == Status::Solved ? 1 : 0;
      solver.warmStart(sol, 1);
      solved += solver.solve(q, sol) == Status::Solved ? 1 : 0;
      solver.coldStart();
    }
  }
  EXPECT_EQ(g_allocations.load() - before, 0) << "allocations during solve";
  EXPECT_GT(solved, 20);
}

}  // namespace

TEST(QpAlloc, CountingWorks) {
  const long before = g_allocations.load();
  // Direct calls of the allocation functions (a new-expression may be elided by the optimizer).
  void* a = ::operator new(16);
  void* b = ::operator new[](32);
  ::operator delete[](b);
  ::operator delete(a);
  EXPECT_GE(g_allocations.load() - before, 2);
}

TEST(QpAlloc, ActiveSetQuadrotor) {
  noAlloc<9, 4>(SolverKind::ActiveSet, {});
}
TEST(QpAlloc, InteriorPointQuadrotor) {
  noAlloc<9, 4>(SolverKind::InteriorPoint, {});
}
TEST(QpAlloc, InteriorPointAllConstraints) {
  qptest::RandomQpOptions o;
  o.N = 12;
  o.ng = 2;
  o.stateBounds = true;
  o.x0Scale = 0.3;
  noAlloc<3, 2>(SolverKind::InteriorPoint, o);
}
TEST(QpAlloc, ActiveSetAllConstraints) {  // the augmented-Lagrangian outer loop
  qptest::RandomQpOptions o;
  o.N = 12;
  o.ng = 2;
  o.stateBounds = true;
  o.x0Scale = 0.3;
  noAlloc<3, 2>(SolverKind::ActiveSet, o);
}
