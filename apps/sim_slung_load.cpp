// `ommpc sim slung-load`: a quadrotor carrying a cable-suspended load, flown by the load-aware
// on-manifold MPC and by the plain quadrotor MPC that ignores the load, on the same plant,
// through the generic closed loop (sim/closed_loop.hpp).
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/sim/slung_load.hpp"
#include "output.hpp"
#include "plot_scripts.hpp"

namespace ommpc::app {

int runSimSlungLoad(const SimSlungLoadOptions& opt) {
  sim::SlungLoadConfig cfg =
      opt.config.empty() ? sim::SlungLoadConfig{} : sim::SlungLoadConfig::load(opt.config);
  if (opt.keys) {
    std::cout << sim::slungLoadSchema().describe(cfg);
    return kExitOk;
  }
  if (!opt.plant.empty()) cfg.plant = opt.plant;
  if (!opt.trajectory.empty()) cfg.trajectory = opt.trajectory;
  if (!opt.seed.empty()) cfg.seed = config::parseSeed(opt.seed, "--seed");
  cfg.validate();
  const std::vector<std::string> controllers =
      opt.controllers.empty() ? sim::slungLoadControllers() : opt.controllers;
  for (std::size_t i = 0; i < controllers.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (controllers[i] == controllers[j])
        throw ConfigError("--controllers: '" + controllers[i] +
                          "' is given twice (each controller runs once)");

  OutputDir out;
  if (!opt.out.empty() || opt.plot)
    out = OutputDir(opt.out.empty() ? "ommpc-out" : opt.out, {"summary.json", "config.yaml"});
  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  std::vector<std::string> summaries, logs;
  std::vector<sim::SlungLoadRun> runs;
  bool diverged = false;
  for (const std::string& name : controllers) {
    const auto progress = [&](double f) {
      if (tty && f < 1.0)
        std::fprintf(stderr, "\rslung-load %s: %3.0f %%", name.c_str(), 100.0 * f);
    };
    runs.push_back(sim::runSlungLoadSimulation(cfg, name, progress));
    if (tty) std::fprintf(stderr, "\r%50s\r", "");
    const sim::SlungLoadRun& run = runs.back();
    diverged = diverged || run.loop.diverged;
    std::string json = sim::loopSummaryJson(run.loop);
    if (out.enabled()) {
      std::ostringstream os;
      sim::writeLoopCsv(os, run.loop);
      logs.push_back(out.write("slung-load-" + name + ".csv", os.str()));
      json = jsonWith(json, "log", "slung-load-" + name + ".csv");
    }
    summaries.push_back(json);
  }
  const std::string json = jsonArray(summaries);
  if (opt.json) {
    std::cout << json;
  } else {
    std::printf("%s, %s plant, load %.2f kg on %.2f m\n", cfg.trajectory.c_str(), cfg.plant.c_str(),
                cfg.loadMass, cfg.cableLength);
    std::printf("%-14s %8s %8s %8s %9s %9s %8s %8s %5s\n", "controller", "load_err", "load_max",
                "quad_err", "swing_err", "residual", "T_min", "step_med", "fail");
    std::printf("%-14s %8s %8s %8s %9s %9s %8s %8s %5s\n", "", "mean m", "m", "mean m", "mean deg",
                "swing deg", "N", "us", "");
    for (const sim::SlungLoadRun& run : runs) {
      const auto& r = run.loop;
      const auto load = r.stats("load_err");
      std::printf("%-14s %8.4f %8.4f %8.4f %9.3f %9.3f %8.3f %8.1f %5d%s\n", r.controller.c_str(),
                  load.mean, load.max, r.stats("quad_err").mean, r.stats("swing_err_deg").mean,
                  run.residualSwingDeg, run.minTension, r.stats("step_us").median, r.solverFailures,
                  r.diverged ? "  STOPPED" : "");
      if (r.diverged) std::printf("  stopped: %s\n", r.divergeReason.c_str());
    }
  }
  writeRunRecord(out, cfg, json);
  if (opt.plot) {
    runPlotScript(out, "plot_slung_load.py", kPlotSlungLoadPy, logs, logs.front());
    if (!opt.json) std::printf("figures written to %s\n", out.dir().c_str());
  }
  return diverged ? kExitDiverged : kExitOk;
}

}  // namespace ommpc::app
