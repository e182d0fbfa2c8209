// `ommpc bench`: the benchmark cases on the user's machine (does it hold 100 Hz?).
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "mpc_cases.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/quadrotor_scenario.hpp"
#include "qp_family.hpp"

namespace ommpc::app {

namespace {
struct Row {
  std::string name;
  double median, p99, max, iters;
  int failures;
  double stateActive = -1.0;  ///< constrained family: QPs with an active state bound or row
  int infeasible = -1;        ///< constrained family: QPs reported infeasible (not timed)
};
}  // namespace

int runBench(const BenchOptions& opt) {
  std::vector<Row> rows;
  for (int N : {8, 20, 40}) {
    for (bool warm : {false, true}) {
      const auto s = bench::runQpFamilyCase(N, warm, qp::SolverKind::ActiveSet, opt.qps);
      rows.push_back({"qp-family/N=" + std::to_string(N) + (warm ? "/warm" : "/cold"), s.median_us,
                      s.p99_us, s.max_us, s.iters_mean, s.count - s.solved});
    }
  }
  for (int N : {8, 20, 40}) {
    for (bool warm : {false, true}) {
      const auto s = bench::runQpFamilyCase(N, warm, qp::SolverKind::Auto, opt.qps, 20240601, true);
      rows.push_back({"qp-family-constrained/N=" + std::to_string(N) + (warm ? "/warm" : "/cold"),
                      s.median_us, s.p99_us, s.max_us, s.iters_mean, s.count - s.solved,
                      s.state_active_fraction, s.infeasible});
    }
  }
  for (int N : {8, 20, 40}) {
    const auto s = bench::runQuadrotorStepCase(N, opt.steps);
    rows.push_back({"quadrotor-step/N=" + std::to_string(N), s.median_us, s.p99_us, s.max_us,
                    s.iters_mean, s.failures});
  }
  // the iterated linearization about the plan: one real-time iteration, K = 3 SQP iterations
  for (int K : {1, 3}) {
    for (int N : {8, 20}) {
      const auto s = bench::runQuadrotorStepCase(N, opt.steps, 7, K);
      rows.push_back(
          {std::string(K == 1 ? "quadrotor-rti" : "quadrotor-sqp3") + "/N=" + std::to_string(N),
           s.median_us, s.p99_us, s.max_us, s.iters_mean, s.failures});
    }
  }
  // The full controller step of the closed loop (reference window sampling, latency prediction,
  // linearization, QP) as `ommpc sim quadrotor` runs it on helix-flips, realistic plant: the
  // default configuration, then one piece swapped at a time.
  {
    struct Variant {
      const char* name;
      const char* discretization;
      const char* model;
      int horizon;
      double rate;
      sim::PlantMode plant;
      const char* weights;
      const char* linearize;
    };
    const Variant variants[] = {
        {"controller/default", "midpoint", "auto", 20, 400.0, sim::PlantMode::Realistic, "default",
         "plan"},
        {"controller/reference", "midpoint", "auto", 20, 400.0, sim::PlantMode::Realistic,
         "default", "reference"},
        {"controller/euler", "euler", "auto", 20, 400.0, sim::PlantMode::Realistic, "default",
         "plan"},
        // the kinematic model at N = 20 does not hold the realistic plant: timed on the ideal one
        {"controller/kinematic", "midpoint", "kinematic", 20, 400.0, sim::PlantMode::Ideal,
         "default", "plan"},
        {"controller/paper", "euler", "kinematic", 8, 0.0, sim::PlantMode::Realistic, "paper",
         "reference"},
    };
    const auto traj = reference::makeTrajectory("helix-flips");
    for (const Variant& v : variants) {
      sim::QuadrotorSimConfig cfg;
      cfg.mpc.discretization = v.discretization;
      cfg.mpc.model = v.model;
      cfg.mpc.horizon = v.horizon;
      cfg.mpc.rate = v.rate;
      cfg.plant = v.plant;
      cfg.mpc.weights = v.weights;
      cfg.mpc.linearize = v.linearize;
      const sim::QuadrotorSummary s = sim::runQuadrotorSimulation(cfg, traj);
      rows.push_back({std::string(v.name) + "/N=" + std::to_string(v.horizon), s.stepUsMedian,
                      s.stepUsP99, s.stepUsMax, 0.0, s.solverFailures + (s.diverged ? 1 : 0)});
    }
  }
  {
    const auto s = bench::runGroundVehicleStepCase(45, opt.steps);
    rows.push_back(
        {"ugv-size-step/N=45", s.median_us, s.p99_us, s.max_us, s.iters_mean, s.failures});
  }
  if (opt.json) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const Row& r : rows) {
      nlohmann::ordered_json o = {{"case", r.name},        {"median_us", r.median},
                                  {"p99_us", r.p99},       {"max_us", r.max},
                                  {"iters_mean", r.iters}, {"failures", r.failures}};
      if (r.infeasible >= 0) {
        o["state_active_fraction"] = r.stateActive;
        o["infeasible"] = r.infeasible;
      }
      a.push_back(o);
    }
    std::printf("%s\n", a.dump(2).c_str());
  } else {
    std::printf("%-34s %10s %10s %10s %8s %8s\n", "case", "median_us", "p99_us", "max_us", "iters",
                "failures");
    for (const Row& r : rows) {
      std::printf("%-34s %10.2f %10.2f %10.2f %8.2f %8d", r.name.c_str(), r.median, r.p99, r.max,
                  r.iters, r.failures);
      if (r.infeasible >= 0)
        std::printf("   (%.1f %% with an active state bound or row, %d infeasible)",
                    100.0 * r.stateActive, r.infeasible);
      std::printf("\n");
    }
    std::printf(
        "\nqp-family: %d QPs per case (docs/qp.md; -constrained: with velocity-error boxes and "
        "attitude-error rows, infeasible QPs counted, not timed); step cases: %d closed-loop steps "
        "(linearize + build + solve); controller/*: every step of a helix-flips flight on the "
        "realistic plant (kinematic: ideal plant; period 2.5 ms at 400 Hz, 10 ms for paper).\n",
        opt.qps, opt.steps);
  }
  int failures = 0;
  for (const Row& r : rows) failures += r.failures;
  return failures == 0 ? 0 : 1;
}

}  // namespace ommpc::app
