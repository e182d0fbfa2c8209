// `ommpc compare`: every controller on every trajectory, and the report.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/flatness.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/compare.hpp"
#include "plot_scripts.hpp"

namespace ommpc::app {

int runCompare(const CompareOptions& opt) {
  sim::QuadrotorSimConfig cfg =
      opt.config.empty() ? sim::QuadrotorSimConfig{} : sim::QuadrotorSimConfig::load(opt.config);
  if (!opt.plant.empty()) cfg.plant = sim::parsePlantMode(opt.plant);
  if (opt.seed >= 0) cfg.seed = static_cast<std::uint64_t>(opt.seed);
  std::vector<std::string> trajs = opt.trajectories;
  if (trajs.empty()) trajs = reference::trajectoryNames();
  std::vector<std::string> ctrls = opt.controllers;
  if (ctrls.empty()) ctrls = sim::comparisonControllers();
  for (const auto& c : ctrls) {  // fail early on a typo
    const auto known = sim::comparisonControllers();
    if (std::find(known.begin(), known.end(), c) == known.end())
      throw ConfigError("unknown controller '" + c + "' (known: " + reference::joinNames(known) +
                        ")");
  }
  const std::string outDir = opt.out.empty() ? "ommpc-report" : opt.out;
  std::filesystem::create_directories(outDir + "/logs");

  const reference::TrajectoryOptions topt = sim::trajectoryOptions(cfg);
  const models::Quadrotor model = sim::vehicleModel(cfg);
  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  std::vector<sim::ComparisonRow> rows;
  for (const auto& tname : trajs) {
    const reference::TrajectoryPtr traj = reference::makeTrajectory(tname, topt);
    const reference::QuadrotorReference ref(traj, model);
    for (const auto& cname : ctrls) {
      if (tty) std::fprintf(stderr, "\r%-14s on %-24s", cname.c_str(), traj->name().c_str());
      const auto ctrl = sim::makeComparisonController(cname, cfg, model, traj->name());
      std::vector<sim::QuadrotorLogRow> log;
      sim::ComparisonRow row;
      row.summary = sim::runQuadrotorClosedLoop(cfg, ref, *ctrl, &log);
      const std::string file = outDir + "/logs/" + cname + "__" + traj->name() + ".csv";
      std::ofstream os(file);
      sim::writeCsvLog(os, log);
      if (!os) throw Error("cannot write " + file);
      rows.push_back(std::move(row));
    }
  }
  if (tty) std::fprintf(stderr, "\r%60s\r", "");

  std::ostringstream json;
  json << "[\n";
  for (std::size_t i = 0; i < rows.size(); ++i)
    json << "  " << sim::comparisonJson(rows[i]) << (i + 1 < rows.size() ? ",\n" : "\n");
  json << "]\n";
  const std::string md = sim::comparisonMarkdown(rows, toString(cfg.plant), cfg.seed);
  {
    std::ofstream m(outDir + "/report.md");
    m << md;
    std::ofstream j(outDir + "/summary.json");
    j << json.str();
    std::ofstream c(outDir + "/config.yaml");
    cfg.write(c);
    if (!m || !j || !c) throw Error("cannot write into " + outDir);
  }
  if (opt.json) {
    std::cout << json.str();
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
    const std::string script = outDir + "/plot_compare.py";
    {
      std::ofstream ps(script);
      ps << kPlotComparePy;
      if (!ps) throw Error("cannot write " + script);
    }
    const std::string cmd = "/usr/bin/python3 '" + script + "' '" + outDir + "'";
    if (std::system(cmd.c_str()) != 0)
      throw Error(
          "the figures and report.html failed (needs /usr/bin/python3 with "
          "python3-matplotlib; --no-figures skips them)");
    if (!opt.json)
      std::printf("report written to %s/report.html and %s/report.md\n", outDir.c_str(),
                  outDir.c_str());
  } else if (!opt.json) {
    std::printf("report written to %s/report.md\n", outDir.c_str());
  }
  return 0;
}

}  // namespace ommpc::app
