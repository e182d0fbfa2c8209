// The slung-load system (models/slung_load.hpp, sim/slung_load.hpp): its flow Jacobians by
// each method, one sample of the flatness reference, and one full control step of the
// load-aware MPC (linearize + build + solve, the reference's window included) at N = 20 and 40
// along the figure eight, the state a small perturbation of the reference.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include "ommpc/models/instances.hpp"
#include "ommpc/sim/slung_load.hpp"

namespace {

using namespace ommpc;
using models::SlungLoad;

void jacobians(benchmark::State& st, JacobianMethod method) {
  const SlungLoad m;
  std::mt19937_64 rng(1);
  const SlungLoad::Point x = m.manifold().random(rng);
  const SlungLoad::Input u(13.7, 0.2, -0.1, 0.3);
  FlowJacobianX<SlungLoad> Jx;
  FlowJacobianU<SlungLoad> Ju;
  for (auto _ : st) {
    flowJacobians(m, x, u, Jx, Ju, method);
    benchmark::DoNotOptimize(Jx.data());
  }
}
void BM_SlungLoadJacobiansAnalytic(benchmark::State& st) {
  jacobians(st, JacobianMethod::Analytic);
}
void BM_SlungLoadJacobiansAutoDiff(benchmark::State& st) {
  jacobians(st, JacobianMethod::AutoDiff);
}
void BM_SlungLoadJacobiansNumeric(benchmark::State& st) {
  jacobians(st, JacobianMethod::Numeric);
}

void BM_SlungLoadReferenceSample(benchmark::State& st) {
  const sim::SlungLoadConfig cfg;
  const SlungLoad m(cfg.modelParams());
  const sim::SlungLoadReference ref(m, std::make_shared<const sim::LoadPath>(cfg));
  SlungLoad::Point x = m.manifold().identity();
  SlungLoad::Input u;
  double t = 0.0;
  for (auto _ : st) {
    ref.sample(t, x, u);
    benchmark::DoNotOptimize(u.data());
    t = t > 20.0 ? 0.0 : t + 0.01;
  }
}

void BM_SlungLoadStep(benchmark::State& st) {
  sim::SlungLoadConfig cfg;
  cfg.horizon = static_cast<int>(st.range(0));
  const SlungLoad m(cfg.modelParams());
  const sim::SlungLoadReference ref(m, std::make_shared<const sim::LoadPath>(cfg));
  OnManifoldMpc<SlungLoad> mpc(m, sim::slungLoadMpcSettings(cfg));
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 1e-3);
  std::vector<double> us;
  double t = 0.0;
  SlungLoad::Point xr = m.manifold().identity();
  SlungLoad::Input ur;
  const auto sample = [&ref](double tk, SlungLoad::Point& xk, SlungLoad::Input& uk) {
    ref.sample(tk, xk, uk);
  };
  for (auto _ : st) {
    ref.sample(t, xr, ur);
    Eigen::Matrix<double, 14, 1> d;
    for (int i = 0; i < 14; ++i) d[i] = g(rng);
    const SlungLoad::Point x = m.manifold().boxplus(xr, d);
    const auto c0 = std::chrono::steady_clock::now();
    const auto& r = mpc.step(x, t, sample);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    st.SetIterationTime(dt);
    us.push_back(dt * 1e6);
    benchmark::DoNotOptimize(r.u.data());
    t = t > 20.0 ? 0.0 : t + 0.01;
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    st.counters["median_us"] = us[us.size() / 2];
    st.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
    st.counters["linearize_us"] = mpc.lastResult().timing.linearizeNs * 1e-3;
  }
}

}  // namespace

BENCHMARK(BM_SlungLoadJacobiansAnalytic);
BENCHMARK(BM_SlungLoadJacobiansAutoDiff);
BENCHMARK(BM_SlungLoadJacobiansNumeric);
BENCHMARK(BM_SlungLoadReferenceSample);
BENCHMARK(BM_SlungLoadStep)->Arg(20)->Arg(40)->UseManualTime()->Iterations(2000);
