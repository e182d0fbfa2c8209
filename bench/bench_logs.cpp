// The cost of writing a closed-loop log (docs/logs.md): the CSV text (the default) against the
// HDF5 file image (`--hdf5`), uncompressed and with shuffle + deflate, for a long run. The rows
// are a realistic-plant helix-flips flight repeated end to end (time shifted) up to the length,
// each repetition with its own noise of 1e-4 on the states, inputs and errors (so that the
// compressor cannot just find the earlier repetition); the counters give the bytes per row.
#include <benchmark/benchmark.h>

#include <random>
#include <sstream>
#include <vector>

#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/quadrotor_scenario.hpp"
#ifdef OMMPC_HAVE_HDF5
#include "hdf5_log.hpp"
#endif

namespace {

using namespace ommpc;

const std::vector<sim::QuadrotorLogRow>& flight() {
  static const std::vector<sim::QuadrotorLogRow> rows = [] {
    sim::QuadrotorSimConfig cfg;
    std::vector<sim::QuadrotorLogRow> log;
    sim::runQuadrotorSimulation(cfg, reference::makeTrajectory("helix-flips"), &log);
    return log;
  }();
  return rows;
}

std::vector<sim::QuadrotorLogRow> rowsOf(std::size_t n) {
  const auto& f = flight();
  std::vector<sim::QuadrotorLogRow> rows;
  rows.reserve(n);
  const double span = f.back().t + 0.01;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1e-4);
  const auto jitter = [&](auto& v) {
    for (int j = 0; j < v.size(); ++j) v[j] += noise(rng);
  };
  for (std::size_t i = 0; i < n; ++i) {
    sim::QuadrotorLogRow r = f[i % f.size()];
    r.t += span * static_cast<double>(i / f.size());
    if (i >= f.size()) {
      for (Eigen::Vector3d* v : {&r.p, &r.pRef, &r.v, &r.vRef, &r.omega}) jitter(*v);
      jitter(r.u);
      jitter(r.uRef);
      jitter(r.q.coeffs());
      r.q.normalize();
      r.posErr += std::abs(noise(rng));
      r.attErrDeg += std::abs(noise(rng));
      r.thrustActual += noise(rng);
    }
    rows.push_back(r);
  }
  return rows;
}

void BM_LogCsv(benchmark::State& st) {
  const auto rows = rowsOf(static_cast<std::size_t>(st.range(0)));
  std::size_t bytes = 0;
  for (auto _ : st) {
    std::ostringstream os;
    sim::writeCsvLog(os, rows);
    bytes = os.str().size();
    benchmark::DoNotOptimize(bytes);
  }
  st.counters["bytes_per_row"] = static_cast<double>(bytes) / static_cast<double>(rows.size());
}
BENCHMARK(BM_LogCsv)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

#ifdef OMMPC_HAVE_HDF5
void hdf5(benchmark::State& st, int deflate) {
  const auto rows = rowsOf(static_cast<std::size_t>(st.range(0)));
  std::size_t bytes = 0;
  for (auto _ : st) {
    const std::string image =
        hdf5::fileImage(sim::quadrotorLogTable(rows), {{"trajectory", "helix-flips"}}, {deflate});
    bytes = image.size();
    benchmark::DoNotOptimize(bytes);
  }
  st.counters["bytes_per_row"] = static_cast<double>(bytes) / static_cast<double>(rows.size());
}
void BM_LogHdf5(benchmark::State& st) {
  hdf5(st, 0);
}
void BM_LogHdf5Deflate1(benchmark::State& st) {
  hdf5(st, 1);
}
BENCHMARK(BM_LogHdf5)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
void BM_LogHdf5Deflate4(benchmark::State& st) {
  hdf5(st, 4);
}
BENCHMARK(BM_LogHdf5Deflate1)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LogHdf5Deflate4)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
#endif

}  // namespace
