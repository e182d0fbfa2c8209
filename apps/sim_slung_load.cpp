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
        throw CommandLineError("--controllers: '" + controllers[i] +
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
    const std::vector<TableColumn> cols{{"controller", "", "", true, true},
                                        {"load_mean", "load_err_mean", "m"},
                                        {"load_max", "load_err_max", "m"},
                                        {"quad_mean", "quad_err_mean", "m"},
                                        {"swing_mean", "swing_err_deg_mean", "deg"},
                                        {"residual", "residual_swing_deg", "deg"},
                                        {"T_min", "tension_min", "N"},
                                        {"step_med", "step_us_median", "us"},
                                        {"step_max", "step_us_max", "us", false},
                                        {"fail", "solver_failures", ""},
                                        {"", "", "", true, true}};
    std::vector<std::vector<std::string>> cells;
    for (const sim::SlungLoadRun& run : runs) {
      const auto& r = run.loop;
      const auto load = r.stats("load_err");
      cells.push_back({r.controller, cellf(load.mean, 4), cellf(load.max, 4),
                       cellf(r.stats("quad_err").mean, 4), cellf(r.stats("swing_err_deg").mean, 3),
                       cellf(run.residualSwingDeg, 3), cellf(run.minTension, 3),
                       cellf(r.stats("step_us").median, 1), cellf(r.stats("step_us").max, 1),
                       std::to_string(r.solverFailures), r.diverged ? "STOPPED" : ""});
    }
    std::fputs(formatTable(cols, cells, opt.wide).c_str(), stdout);
    for (const sim::SlungLoadRun& run : runs)
      if (run.loop.diverged)
        std::printf("%s: stopped: %s\n", run.loop.controller.c_str(),
                    run.loop.divergeReason.c_str());
  }
  writeRunRecord(out, cfg, json);
  if (opt.plot) {
    runPlotScript(out, "plot_slung_load.py", kPlotSlungLoadPy, logs, logs.front());
    if (!opt.json) std::printf("figures written to %s\n", out.dir().c_str());
  }
  return diverged ? kExitDiverged : kExitOk;
}

}  // namespace ommpc::app
