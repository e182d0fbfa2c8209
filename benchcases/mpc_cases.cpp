#include "mpc_cases.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <variant>

#include "ommpc/models/ground_vehicle.hpp"
#include "ommpc/models/instances.hpp"
#include "ommpc/models/quadrotor.hpp"

namespace ommpc::bench {

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * v.size())) - 1)];
  };
  p.median = at(0.5);
  p.p99 = at(0.99);
  p.max = v.back();
  p.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  return p;
}

namespace {

using models::GroundVehicle;
using models::Quadrotor;

template <class Sys>
struct Loop {
  using Mpc = OnManifoldMpc<Sys>;
  Sys sys;
  Mpc mpc;
  std::vector<typename Sys::State::Point> xd;
  std::vector<typename Sys::Input> ud;
  typename Sys::State::Point x;
  typename Sys::State::Tangent kickScale;
  std::mt19937_64 rng;
  int k = 0;
  double dt;
  std::vector<double> total, lin, build, solve, iters;
  int failures = 0, active = 0;

  Loop(Sys s, const typename Mpc::Settings& set, int maxSteps, std::uint64_t seed)
      : sys(std::move(s)), mpc(sys, set), rng(seed), dt(set.dt) {
    total.reserve(maxSteps);
    lin.reserve(maxSteps);
    build.reserve(maxSteps);
    solve.reserve(maxSteps);
    iters.reserve(maxSteps);
  }

  double step() {
    const int N = mpc.horizon();
    if (k + N + 1 > static_cast<int>(xd.size())) k = 0;  // wrap around (never in the cases)
    const auto t0 = std::chrono::steady_clock::now();
    const auto& r = mpc.step(x, std::span(xd).subspan(k, N + 1), std::span(ud).subspan(k, N));
    const auto t1 = std::chrono::steady_clock::now();
    const double ns = std::chrono::duration<double, std::nano>(t1 - t0).count();
    total.push_back(ns);
    lin.push_back(static_cast<double>(r.timing.linearizeNs));
    build.push_back(static_cast<double>(r.timing.buildNs));
    solve.push_back(static_cast<double>(r.timing.solveNs));
    iters.push_back(r.iterations);
    if (r.fallback) ++failures;
    const auto& s = mpc.settings();
    bool isActive = false;
    for (const auto& u : r.plan) {
      isActive = isActive || ((u - s.uMin).array().abs() < 1e-7).any() ||
                 ((s.uMax - u).array().abs() < 1e-7).any();
    }
    if (isActive) ++active;
    // plant: the model plus a random kick
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    typename Sys::State::Tangent kick;
    for (int i = 0; i < kick.size(); ++i) kick[i] = kickScale[i] * U(rng);
    x = sys.manifold().boxplus(discreteStep(sys, x, r.u, dt), kick);
    ++k;
    return ns;
  }

  StepStats stats() const {
    StepStats st;
    st.N = mpc.horizon();
    st.count = static_cast<int>(total.size());
    st.failures = failures;
    const Percentiles p = percentiles(total);
    st.median_us = p.median / 1e3;
    st.p99_us = p.p99 / 1e3;
    st.max_us = p.max / 1e3;
    st.mean_us = p.mean / 1e3;
    st.iters_mean = percentiles(iters).mean;
    st.linearize_us_median = percentiles(lin).median / 1e3;
    st.build_us_median = percentiles(build).median / 1e3;
    st.solve_us_median = percentiles(solve).median / 1e3;
    st.active_fraction = st.count ? static_cast<double>(active) / st.count : 0.0;
    return st;
  }
};

std::unique_ptr<Loop<Quadrotor>> makeQuadrotorLoop(int N, int maxSteps, std::uint64_t seed,
                                                   int iterations) {
  models::QuadrotorParams p;
  p.rateMax = 12.0;
  const Quadrotor q(p);
  OnManifoldMpc<Quadrotor>::Settings s;
  s.horizon = N;
  s.dt = 0.01;
  s.Q = models::paperStateWeight();
  s.P = s.Q;
  s.R = models::paperInputWeight();
  s.uMin = q.inputLowerBound();
  s.uMax = q.inputUpperBound();
  if (iterations > 0) {
    s.linearizeAbout = LinearizeAbout::Plan;
    s.sqp.maxIterations = iterations;
    s.sqp.tolerance = 0.0;
  }
  auto loop = std::make_unique<Loop<Quadrotor>>(q, s, maxSteps, seed);
  const int len = maxSteps + N + 1;
  loop->xd.reserve(len);
  loop->ud.reserve(len);
  Quadrotor::Point x = q.manifold().identity();
  for (int k = 0; k < len; ++k) {
    const double t = k * s.dt;
    const Quadrotor::Input u(20.0 + 17.0 * std::sin(2.1 * t), 11.0 * std::sin(3.1 * t),
                             11.0 * std::cos(2.3 * t), 5.0 * std::sin(1.1 * t));
    loop->xd.push_back(x);
    loop->ud.push_back(u);
    x = discreteStep(q, x, u, s.dt);
  }
  loop->kickScale << 0.002, 0.002, 0.002, 0.1, 0.1, 0.1, 0.03, 0.03, 0.03;
  loop->x = q.manifold().boxplus(loop->xd[0], (loop->kickScale * 5.0).eval());
  return loop;
}

std::unique_ptr<Loop<GroundVehicle>> makeGroundVehicleLoop(int N, int maxSteps,
                                                           std::uint64_t seed) {
  const GroundVehicle g(Surface(makeHillsSurface(2.0, 20.0, 25.0, FunctionSurface::wholePlane())));
  OnManifoldMpc<GroundVehicle>::Settings s;
  s.horizon = N;
  s.dt = 0.02;
  s.Q = Eigen::Vector3d(10, 10, 10).asDiagonal();
  s.P = s.Q;
  s.R = Eigen::Vector2d(0.5, 0.5).asDiagonal();
  s.uMin = GroundVehicle::Input(0.0, -1.5);
  s.uMax = GroundVehicle::Input(3.0, 1.5);
  auto loop = std::make_unique<Loop<GroundVehicle>>(g, s, maxSteps, seed);
  const int len = maxSteps + N + 1;
  loop->xd.reserve(len);
  loop->ud.reserve(len);
  GroundVehicle::Point x = g.makeState(Eigen::Vector2d(0.0, 0.0), 0.0);
  for (int k = 0; k < len; ++k) {
    const double t = k * s.dt;
    const GroundVehicle::Input u(2.4, 0.6 * std::sin(0.4 * t));
    loop->xd.push_back(x);
    loop->ud.push_back(u);
    x = discreteStep(g, x, u, s.dt);
  }
  loop->kickScale << 0.01, 0.01, 0.01;
  loop->x = g.manifold().boxplus(loop->xd[0], Eigen::Vector3d(0.2, -0.2, 0.1));
  return loop;
}

}  // namespace

struct StepRunner::Impl {
  std::variant<std::unique_ptr<Loop<Quadrotor>>, std::unique_ptr<Loop<GroundVehicle>>> loop;
};

StepRunner::StepRunner(Kind kind, int N, int maxSteps, std::uint64_t seed, int iterations)
    : impl_(new Impl) {
  if (kind == Kind::Quadrotor) {
    impl_->loop = makeQuadrotorLoop(N, maxSteps, seed, iterations);
  } else {
    impl_->loop = makeGroundVehicleLoop(N, maxSteps, seed);
  }
}
StepRunner::~StepRunner() = default;
double StepRunner::step() {
  return std::visit([](auto& l) { return l->step(); }, impl_->loop);
}
const std::vector<double>& StepRunner::times() const {
  return std::visit([](const auto& l) -> const std::vector<double>& { return l->total; },
                    impl_->loop);
}
const std::vector<double>& StepRunner::iterations() const {
  return std::visit([](const auto& l) -> const std::vector<double>& { return l->iters; },
                    impl_->loop);
}
StepStats StepRunner::stats() const {
  return std::visit([](const auto& l) { return l->stats(); }, impl_->loop);
}

StepStats runQuadrotorStepCase(int N, int steps, std::uint64_t seed, int iterations) {
  StepRunner r(StepRunner::Kind::Quadrotor, N, steps, seed, iterations);
  for (int i = 0; i < steps; ++i) r.step();
  return r.stats();
}

StepStats runGroundVehicleStepCase(int N, int steps, std::uint64_t seed) {
  StepRunner r(StepRunner::Kind::GroundVehicle, N, steps, seed);
  for (int i = 0; i < steps; ++i) r.step();
  return r.stats();
}

}  // namespace ommpc::bench
