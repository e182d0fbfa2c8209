// Google Benchmark cases for the OCP-QP solvers on the standard quadrotor family
// (benchcases/qp_family.hpp).  Each benchmark iteration runs a whole family case (2000 QPs,
// or fewer for the scaling sweep) and reports per-QP median/p99/max times (us) and iterations
// as counters.
#include <benchmark/benchmark.h>

#include <initializer_list>

#include "ommpc/models/instances.hpp"  // links the library's 9x4 and 3x2 solvers
#include "ommpc/qp/solver.hpp"
#include "qp_family.hpp"

namespace {

using ommpc::qp::SolverKind;

void reportCase(benchmark::State& state, int N, bool warm, SolverKind kind, int count,
                bool constrained = false) {
  ommpc::bench::QpFamilyStats s;
  for (auto _ : state) {
    s = ommpc::bench::runQpFamilyCase(N, warm, kind, count, 20240601, constrained);
    state.SetIterationTime(s.mean_us * 1e-6);  // manual time = mean per-QP time
  }
  state.counters["median_us"] = s.median_us;
  state.counters["p99_us"] = s.p99_us;
  state.counters["max_us"] = s.max_us;
  state.counters["iters"] = s.iters_mean;
  state.counters["solved"] = s.solved;
  state.counters["active"] = s.active_fraction;
  if (constrained) {
    state.counters["state_active"] = s.state_active_fraction;
    state.counters["infeasible"] = s.infeasible;
  }
}

// The constrained family (velocity-error boxes and attitude-error rows, shared/bench).
void BM_QpFamilyConstrained(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const bool warm = state.range(1) != 0;
  const auto kind = static_cast<SolverKind>(state.range(2));
  reportCase(state, N, warm, kind, 2000, true);
}

void BM_QpFamily(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const bool warm = state.range(1) != 0;
  const auto kind = static_cast<SolverKind>(state.range(2));
  reportCase(state, N, warm, kind, 2000);
}

void BM_QpScaling(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const bool warm = state.range(1) != 0;
  const auto kind = static_cast<SolverKind>(state.range(2));
  reportCase(state, N, warm, kind, N >= 64 ? 200 : 500);
}

// Every (N, warm, solver) of the lists, in that nesting (solver outermost).
void cases(benchmark::internal::Benchmark* b, std::initializer_list<SolverKind> kinds,
           std::initializer_list<int> horizons, std::initializer_list<int> warms,
           const char* solverName) {
  for (SolverKind kind : kinds)
    for (int N : horizons)
      for (int warm : warms) b->Args({N, warm, static_cast<int>(kind)});
  b->ArgNames({"N", "warm", solverName});
}
void familyArgs(benchmark::internal::Benchmark* b) {
  cases(b, {SolverKind::ActiveSet, SolverKind::InteriorPoint}, {8, 20, 40}, {0, 1},
        "solver(0=ipm,1=as)");
}
// The constrained family also with Auto (the interior point cold from N = 12, the active set warm).
void constrainedArgs(benchmark::internal::Benchmark* b) {
  cases(b, {SolverKind::ActiveSet, SolverKind::InteriorPoint, SolverKind::Auto}, {8, 20, 40},
        {0, 1}, "solver(0=ipm,1=as,2=auto)");
}
void scalingArgs(benchmark::internal::Benchmark* b) {
  cases(b, {SolverKind::ActiveSet, SolverKind::InteriorPoint}, {8, 16, 32, 64, 128, 200}, {1},
        "solver(0=ipm,1=as)");
}

}  // namespace

BENCHMARK(BM_QpFamilyConstrained)
    ->Apply(constrainedArgs)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(1);
BENCHMARK(BM_QpFamily)
    ->Apply(familyArgs)
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QpScaling)
    ->Apply(scalingArgs)
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);
