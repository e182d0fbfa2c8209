// ns per call of ⊞, ⊟, ⊕, G_x and G_f for SO(3), S² and the quadrotor state R³×R³×SO(3).
#include <benchmark/benchmark.h>

#include <array>
#include <ommpc/manifold/manifold.hpp>
#include <random>

namespace {

using namespace ommpc;
using Quad = Product<Named<"p", R3>, Named<"v", R3>, Named<"R", SO3>>;

// A ring of inputs so that nothing is hoisted out of the loop.
template <class M>
struct Inputs {
  static constexpr int kCount = 64;
  std::array<typename M::Point, kCount> x, y;
  std::array<typename M::Tangent, kCount> d;
  std::array<typename M::Flow, kCount> v;
  explicit Inputs(const M& m) {
    std::mt19937_64 rng(42);
    std::normal_distribution<double> n(0.0, 0.3);
    for (int i = 0; i < kCount; ++i) {
      x[i] = m.random(rng);
      y[i] = m.random(rng);
      d[i] = 0.5 * m.boxminus(y[i], x[i]);
      for (int j = 0; j < m.flowDim(); ++j) v[i][j] = n(rng);
    }
  }
};

template <class M>
void Boxplus(benchmark::State& st) {
  const M m;
  const Inputs<M> in(m);
  int i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(m.boxplus(in.x[i], in.d[i]));
    i = (i + 1) % Inputs<M>::kCount;
  }
}
template <class M>
void Boxminus(benchmark::State& st) {
  const M m;
  const Inputs<M> in(m);
  int i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(m.boxminus(in.y[i], in.x[i]));
    i = (i + 1) % Inputs<M>::kCount;
  }
}
template <class M>
void Oplus(benchmark::State& st) {
  const M m;
  const Inputs<M> in(m);
  int i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(m.oplus(in.x[i], in.v[i]));
    i = (i + 1) % Inputs<M>::kCount;
  }
}
template <class M>
void Gx(benchmark::State& st) {
  const M m;
  const Inputs<M> in(m);
  int i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(m.Gx(in.x[i], in.v[i]));
    i = (i + 1) % Inputs<M>::kCount;
  }
}
template <class M>
void Gf(benchmark::State& st) {
  const M m;
  const Inputs<M> in(m);
  int i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(m.Gf(in.x[i], in.v[i]));
    i = (i + 1) % Inputs<M>::kCount;
  }
}

#define OMMPC_MANIFOLD_BENCH(M)                          \
  BENCHMARK_TEMPLATE(Boxplus, M)->Name(#M "/boxplus");   \
  BENCHMARK_TEMPLATE(Boxminus, M)->Name(#M "/boxminus"); \
  BENCHMARK_TEMPLATE(Oplus, M)->Name(#M "/oplus");       \
  BENCHMARK_TEMPLATE(Gx, M)->Name(#M "/Gx");             \
  BENCHMARK_TEMPLATE(Gf, M)->Name(#M "/Gf")

OMMPC_MANIFOLD_BENCH(SO3);
OMMPC_MANIFOLD_BENCH(S2);
OMMPC_MANIFOLD_BENCH(Quad);

}  // namespace
