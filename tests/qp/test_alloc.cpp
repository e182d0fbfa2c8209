// No heap allocation in solve()/warmStart() after setup (global operator new counting).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "ommpc/qp/qp.hpp"
#include "random_qp.hpp"

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace {
std::atomic<long> gAllocs{0};
}

void* operator new(std::size_t n) {
  ++gAllocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++gAllocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  ++gAllocs;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return ::operator new(n, a);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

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
  const long before = gAllocs.load();
  int solved = 0;
  for (int rep = 0; rep < 3; ++rep) {
    for (auto& q : qps) {
      solved += solver.solve(q, sol) == Status::Solved ? 1 : 0;
      solver.warmStart(sol, 1);
      solved += solver.solve(q, sol) == Status::Solved ? 1 : 0;
      solver.coldStart();
    }
  }
  EXPECT_EQ(gAllocs.load() - before, 0) << "allocations during solve";
  EXPECT_GT(solved, 20);
}

}  // namespace

TEST(QpAlloc, CountingWorks) {
  const long before = gAllocs.load();
  // Direct calls of the allocation functions (a new-expression may be elided by the optimizer).
  void* a = ::operator new(16);
  void* b = ::operator new[](32);
  ::operator delete[](b);
  ::operator delete(a);
  EXPECT_GE(gAllocs.load() - before, 2);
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
