// `ommpc sim pendulum`: the on-manifold MPC pointing a 3-D pendulum through both poles, through
// the generic closed loop (sim/closed_loop.hpp).
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/sim/pendulum.hpp"
#include "output.hpp"
#include "plot_scripts.hpp"

namespace ommpc::app {

int runSimPendulum(const SimPendulumOptions& opt) {
  sim::PendulumConfig cfg =
      opt.config.empty() ? sim::PendulumConfig{} : sim::PendulumConfig::load(opt.config);
  if (opt.keys) {
    std::cout << sim::pendulumSchema().describe(cfg);
    return kExitOk;
  }
  if (!opt.plant.empty()) cfg.plant = opt.plant;
  if (!opt.seed.empty()) cfg.seed = config::parseSeed(opt.seed, "--seed");
  if (opt.startAngle) cfg.startAngleDeg = *opt.startAngle;
  cfg.validate();

  OutputDir out;
  if (!opt.out.empty() || opt.plot)
    out = OutputDir(opt.out.empty() ? "ommpc-out" : opt.out, {"summary.json", "config.yaml"});
  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  const auto progress = [&](double f) {
    if (tty && f < 1.0) std::fprintf(stderr, "\rpendulum: %3.0f %%", 100.0 * f);
  };
  const sim::PendulumRun run = sim::runPendulumSimulation(cfg, progress);
  if (tty) std::fprintf(stderr, "\r%40s\r", "");
  std::string json = sim::loopSummaryJson(run.loop);
  std::string logFile;
  if (out.enabled()) {
    std::ostringstream os;
    sim::writeLoopCsv(os, run.loop);
    logFile = out.write("pendulum.csv", os.str());
    json = jsonWith(json, "log", "pendulum.csv");
  }
  json = jsonPretty(json);
  if (opt.json) {
    std::cout << json;
  } else {
    const std::vector<TableColumn> cols{{"plant", "", "", true, true},
                                        {"start", "start_angle_deg", "deg"},
                                        {"to_1deg", "time_to_1deg_s", "s"},
                                        {"settled", "angle_err_after_settle_mean_deg", "deg"},
                                        {"settled_max", "angle_err_after_settle_max_deg", "deg"},
                                        {"err_mean", "angle_err_deg_mean", "deg"},
                                        {"step_med", "step_us_median", "us"},
                                        {"step_max", "step_us_max", "us", false},
                                        {"fail", "solver_failures", ""},
                                        {"", "", "", true, true}};
    std::fputs(
        formatTable(
            cols,
            {{cfg.plant, cellf(cfg.startAngleDeg, 1), cellf(run.timeTo1Deg, 3),
              cellf(run.errAfterSettleMeanDeg, 2, true), cellf(run.errAfterSettleMaxDeg, 2, true),
              cellf(run.loop.stats("angle_err_deg").mean, 3),
              cellf(run.loop.stats("step_us").median, 1), cellf(run.loop.stats("step_us").max, 1),
              std::to_string(run.loop.solverFailures),
              run.loop.diverged ? "STOPPED" : (run.timeTo1Deg < 0 ? "never within 1 deg" : "")}},
            opt.wide)
            .c_str(),
        stdout);
    if (run.loop.diverged) std::printf("stopped: %s\n", run.loop.divergeReason.c_str());
  }
  writeRunRecord(out, cfg, json);
  if (opt.plot) {
    runPlotScript(out, "plot_pendulum.py", kPlotPendulumPy, {logFile}, logFile);
    if (!opt.json) std::printf("figures written to %s\n", out.dir().c_str());
  }
  return run.loop.diverged ? kExitDiverged : kExitOk;
}

}  // namespace ommpc::app
