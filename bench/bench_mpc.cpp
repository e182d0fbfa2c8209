// Full on-manifold MPC control steps (linearize + build + solve) in closed loop: the quadrotor
// at N = 8 and 20 over 10,000 consecutive steps (the paper's linearization along the
// reference, one real-time iteration about the plan, and K = 3 SQP iterations), the
// ground-vehicle-sized problem at N = 45, and the quadrotor step from N = 8 to 200. Counters:
// median / p99 / max µs per step.
#include <benchmark/benchmark.h>

#include "mpc_cases.hpp"

namespace {

using ommpc::bench::StepRunner;

void report(benchmark::State& st, const StepRunner& r) {
  const auto s = r.stats();
  st.counters["median_us"] = s.median_us;
  st.counters["p99_us"] = s.p99_us;
  st.counters["max_us"] = s.max_us;
  st.counters["iters"] = s.iters_mean;
  st.counters["failures"] = s.failures;
  st.counters["linearize_us"] = s.linearize_us_median;
  st.counters["solve_us"] = s.solve_us_median;
  st.counters["active"] = s.active_fraction;
}

void run(benchmark::State& st, StepRunner::Kind kind, int iterations = 0) {
  const int N = static_cast<int>(st.range(0));
  const int steps = static_cast<int>(st.max_iterations);
  StepRunner r(kind, N, steps, 7, iterations);
  for (auto _ : st) st.SetIterationTime(r.step() * 1e-9);
  report(st, r);
}

void BM_QuadrotorStep(benchmark::State& st) {
  run(st, StepRunner::Kind::Quadrotor);
}
// The iterated linearization (LinearizeAbout::Plan): one real-time iteration, and K = 3 SQP.
void BM_QuadrotorRtiStep(benchmark::State& st) {
  run(st, StepRunner::Kind::Quadrotor, 1);
}
void BM_QuadrotorSqp3Step(benchmark::State& st) {
  run(st, StepRunner::Kind::Quadrotor, 3);
}
void BM_GroundVehicleStep(benchmark::State& st) {
  run(st, StepRunner::Kind::GroundVehicle);
}

BENCHMARK(BM_QuadrotorStep)
    ->Arg(8)
    ->Arg(20)
    ->Arg(40)
    ->Iterations(10000)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QuadrotorRtiStep)
    ->Arg(8)
    ->Arg(20)
    ->Iterations(10000)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QuadrotorSqp3Step)
    ->Arg(8)
    ->Arg(20)
    ->Iterations(10000)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GroundVehicleStep)
    ->Arg(45)
    ->Iterations(10000)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QuadrotorStep)
    ->Name("BM_QuadrotorStepScaling")
    ->Arg(8)
    ->Arg(16)
    ->Arg(32)
    ->Arg(64)
    ->Arg(128)
    ->Arg(200)
    ->Iterations(2000)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
