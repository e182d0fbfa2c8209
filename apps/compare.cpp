// `ommpc compare`: every controller on every trajectory, and the report.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/io/files.hpp"
#include "ommpc/reference/flatness.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/compare.hpp"
#include "output.hpp"
#include "plot_scripts.hpp"

namespace ommpc::app {

int runCompare(const CompareOptions& opt) {
  sim::QuadrotorSimConfig cfg =
      opt.config.empty() ? sim::QuadrotorSimConfig{} : sim::QuadrotorSimConfig::load(opt.config);
  if (!opt.plant.empty()) cfg.plant = sim::parsePlantMode(opt.plant);
  if (!opt.seed.empty()) cfg.seed = parseSeed(opt.seed, "--seed");
  std::vector<std::string> trajs = opt.trajectories;
  if (trajs.empty()) trajs = reference::trajectoryNames();
  // every name checked before anything flies (a typo fails early)
  const std::vector<std::string> ctrls = sim::resolveComparisonControllers(opt.controllers);
  const reference::TrajectoryOptions topt = sim::trajectoryOptions(cfg);
  const models::Quadrotor model = sim::vehicleModel(cfg);
  // every trajectory is resolved before anything flies or is written
  std::vector<reference::TrajectoryPtr> trajectories;
  for (const auto& tname : trajs) trajectories.push_back(reference::makeTrajectory(tname, topt));

  OutputDir out(opt.out.empty() ? "ommpc-report" : opt.out,
                {"summary.json", "config.yaml", "report.md", "report.html"});
  io::ensureDirectory(out.path("logs"));
  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  std::vector<sim::ComparisonRow> rows;
  std::vector<std::string> objects, logFiles;
  for (const reference::TrajectoryPtr& traj : trajectories) {
    const reference::QuadrotorReference ref(traj, model);
    const std::string stem = out.uniqueName(traj->name(), "");
    for (const auto& cname : ctrls) {
      if (tty) std::fprintf(stderr, "\r%-14s on %-24s", cname.c_str(), traj->name().c_str());
      const auto ctrl = sim::makeComparisonController(cname, cfg, model, traj->name());
      std::vector<sim::QuadrotorLogRow> log;
      sim::ComparisonRow row;
      row.summary = sim::runQuadrotorClosedLoop(cfg, ref, *ctrl, &log);
      row.stem = stem;
      const std::string name = "logs/" + cname + "__" + stem + ".csv";
      std::ostringstream os;
      sim::writeCsvLog(os, log);
      logFiles.push_back(out.write(name, os.str()));
      objects.push_back(jsonWith(sim::comparisonJson(row), "log", name));
      rows.push_back(std::move(row));
    }
  }
  if (tty) std::fprintf(stderr, "\r%60s\r", "");

  const std::string json = jsonArray(objects);
  std::ostringstream c;
  cfg.write(c);
  out.write("config.yaml", c.str());
  out.write("report.md", sim::comparisonMarkdown(rows, toString(cfg.plant), cfg.seed));
  if (opt.json) {
    std::cout << json;
  } else {
    std::printf("%-13s %-22s %9s %9s %9s %9s %7s %9s\n", "controller", "trajectory", "pos_mean",
                "pos_max", "att_mean", "att_max", "failed", "step_med");
    for (const auto& r : rows) {
      const auto& s = r.summary;
      std::printf("%-13s %-22s %9.4f %9.4f %9.2f %9.2f %7s %9.1f\n", s.controller.c_str(),
                  s.trajectory.c_str(), s.posErrMean, s.posErrMax, s.attErrMeanDeg, s.attErrMaxDeg,
                  r.failed() ? "yes" : "no", s.stepUsMedian);
    }
  }
  if (!opt.noFigures) {
    std::vector<std::string> args{out.dir()};
    args.insert(args.end(), logFiles.begin(), logFiles.end());
    runPlotScript(out, "plot_compare.py", kPlotComparePy, args,
                  "the figures and report.html (--no-figures skips them)");
  }
  out.write("summary.json", json);  // last: its presence says the report is complete
  if (!opt.json) {
    if (!opt.noFigures)
      std::printf("report written to %s/report.html and %s/report.md\n", out.dir().c_str(),
                  out.dir().c_str());
    else
      std::printf("report written to %s/report.md\n", out.dir().c_str());
  }
  return 0;
}

}  // namespace ommpc::app
