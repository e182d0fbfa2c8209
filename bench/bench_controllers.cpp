// Control-step time of each controller of the comparison study (docs/baselines.md): one call of
// step() on the estimate of a closed loop flying the polynomial trajectory (every controller
// can fly it) on the realistic plant, and for the flip-capable ones the vertical loop.
#include <benchmark/benchmark.h>

#include <string>

#include "ommpc/reference/flatness.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/compare.hpp"
#include "ommpc/sim/quadrotor_plant.hpp"

namespace {

void BM_ControllerStep(benchmark::State& state, const std::string& controller,
                       const std::string& trajectory) {
  const ommpc::sim::QuadrotorSimConfig cfg;
  const ommpc::models::Quadrotor model = ommpc::sim::vehicleModel(cfg);
  const ommpc::reference::QuadrotorReference ref(ommpc::reference::makeTrajectory(trajectory),
                                                 model);
  auto ctrl = ommpc::sim::makeComparisonController(controller, cfg, model, trajectory);
  ommpc::sim::QuadrotorPlant plant(cfg.plantParams, ommpc::sim::PlantMode::Realistic, 1);
  ommpc::models::Quadrotor::Point xd;
  ommpc::models::Quadrotor::Input ud;
  ref.sample(0.0, xd, ud);
  plant.reset(xd, ud);
  const double h = ctrl->period();
  double t = 0.0;
  for (auto _ : state) {
    const auto x = plant.estimate();
    const auto out = ctrl->step(t, x, ref);
    benchmark::DoNotOptimize(out.u);
    state.PauseTiming();
    plant.command(out.u);
    plant.advance(h);
    t += h;
    if (t > ref.duration()) {  // start over
      t = 0.0;
      plant.reset(xd, ud);
      ctrl->reset();
    }
    state.ResumeTiming();
  }
}

}  // namespace

BENCHMARK_CAPTURE(BM_ControllerStep, ommpc / polynomial, std::string("ommpc"),
                  std::string("polynomial"));
BENCHMARK_CAPTURE(BM_ControllerStep, ommpc_reference / polynomial, std::string("ommpc-reference"),
                  std::string("polynomial"));
BENCHMARK_CAPTURE(BM_ControllerStep, euler_mpc / polynomial, std::string("euler-mpc"),
                  std::string("polynomial"));
BENCHMARK_CAPTURE(BM_ControllerStep, attitude_mpc / polynomial, std::string("attitude-mpc"),
                  std::string("polynomial"));
BENCHMARK_CAPTURE(BM_ControllerStep, geometric / polynomial, std::string("geometric"),
                  std::string("polynomial"));
BENCHMARK_CAPTURE(BM_ControllerStep, ommpc / vertical_circle_flips, std::string("ommpc"),
                  std::string("vertical-circle-flips"));
BENCHMARK_CAPTURE(BM_ControllerStep, geometric / vertical_circle_flips, std::string("geometric"),
                  std::string("vertical-circle-flips"));
