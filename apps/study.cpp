// `ommpc tune`, `ommpc ablation` and `ommpc study`: closed-loop studies over trajectories and
// seeds (sim/study.hpp).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/io/files.hpp"
#include "ommpc/sim/compare.hpp"
#include "ommpc/sim/identify.hpp"
#include "ommpc/sim/study.hpp"
#include "output.hpp"

namespace ommpc::app {

namespace {

sim::QuadrotorSimConfig studyConfig(const StudyOptions& opt) {
  sim::QuadrotorSimConfig cfg =
      opt.config.empty() ? sim::QuadrotorSimConfig{} : sim::QuadrotorSimConfig::load(opt.config);
  if (!opt.plant.empty()) cfg.plant = sim::parsePlantMode(opt.plant);
  return cfg;
}

std::vector<std::uint64_t> seedsOr(const StudyOptions& opt, std::vector<std::uint64_t> dflt) {
  if (opt.seeds.empty()) return dflt;
  std::vector<std::uint64_t> seeds;
  for (const std::string& s : opt.seeds) seeds.push_back(config::parseSeed(s, "--seeds"));
  return seeds;
}

std::vector<std::string> trajectoriesOf(const StudyOptions& opt) {
  return opt.trajectories.empty() ? sim::trackingTrajectories() : opt.trajectories;
}

std::string seedList(const std::vector<std::uint64_t>& seeds) {
  std::ostringstream o;
  for (std::size_t i = 0; i < seeds.size(); ++i) o << (i ? "," : "") << seeds[i];
  return o.str();
}

std::string cell(const sim::StudyCell& c) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f / %.2f%s", c.posErrMean, c.attErrMeanDeg,
                c.failedRuns ? " (failed)" : "");
  return buf;
}

// The Markdown table of a study: one row per trajectory, one column per result set.
std::string resultsTable(sim::PlantMode plant, const std::vector<std::uint64_t>& seeds,
                         const std::vector<std::string>& columns,
                         const std::vector<std::vector<sim::StudyCell>>& results) {
  std::ostringstream md;
  md << "Mean position error (m) / mean attitude error (°), " << toString(plant)
     << " plant, mean over seeds " << seedList(seeds) << ".\n\n| trajectory |";
  for (const auto& c : columns) md << ' ' << c << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < columns.size(); ++i) md << "---|";
  md << '\n';
  for (std::size_t t = 0; !results.empty() && t < results[0].size(); ++t) {
    md << "| " << results[0][t].trajectory << " |";
    for (const auto& r : results) md << ' ' << cell(r[t]) << " |";
    md << '\n';
  }
  return md.str();
}

// The table of a study for the terminal: one row per trajectory and result set, in 100 columns;
// `wide`: the Markdown table of resultsTable (one column per result set, as -o writes it).
// `json`: the verb has JSON output (study): the legend names its keys; otherwise (ablation) it
// says what each column shows.
std::string terminalTable(const char* setName, sim::PlantMode plant,
                          const std::vector<std::uint64_t>& seeds,
                          const std::vector<std::string>& columns,
                          const std::vector<std::vector<sim::StudyCell>>& results, bool wide,
                          bool json) {
  if (wide) return resultsTable(plant, seeds, columns, results);
  const std::vector<TableColumn> cols =
      json ? std::vector<TableColumn>{{"trajectory", "", "", true, true},
                                      {setName, "", "", true, true},
                                      {"pos_mean", "pos_err_mean_m", "m"},
                                      {"att_mean", "att_err_mean_deg", "deg"},
                                      {"step_p99", "step_us_p99_max", "us"},
                                      {"failed", "failed_runs", ""},
                                      {"runs", "runs", ""}}
           : std::vector<TableColumn>{{"trajectory", "", "", true, true},
                                      {setName, "", "", true, true},
                                      {"pos_mean", "mean position error", "m"},
                                      {"att_mean", "mean attitude error", "deg"},
                                      {"step_p99", "largest p99 control step", "us"},
                                      {"failed", "runs failed", ""},
                                      {"runs", "runs (trajectory x seed)", ""}};
  std::vector<std::vector<std::string>> cells;
  for (std::size_t t = 0; !results.empty() && t < results[0].size(); ++t)
    for (std::size_t k = 0; k < results.size(); ++k) {
      const sim::StudyCell& c = results[k][t];
      cells.push_back({c.trajectory, columns[k], cellf(c.posErrMean, 4), cellf(c.attErrMeanDeg, 2),
                       cellf(c.stepUsP99, 1), std::to_string(c.failedRuns),
                       std::to_string(c.runs)});
    }
  std::ostringstream o;
  o << "Means over seeds " << seedList(seeds) << ", " << toString(plant) << " plant.\n"
    << formatTable(cols, cells, false, json ? "JSON keys:" : "Columns:");
  return o.str();
}

// The line under a study's table: the level the estimate's biases set (sim::estimateBiasFloor).
std::string floorLine(const sim::QuadrotorSimConfig& cfg, const std::vector<std::uint64_t>& seeds) {
  const sim::BiasFloor f = sim::estimateBiasFloor(cfg, seeds);
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "\nThe estimate's bias, which no controller flying on the estimate can see (the "
                "errors of\nsmooth flights sit near it): mean |b_p| = %.4f m, mean |b_theta| = "
                "%.2f deg over these seeds.\n",
                f.position, f.attitudeDeg);
  return buf;
}

}  // namespace

int runTune(const StudyOptions& opt) {
  const sim::QuadrotorSimConfig cfg = studyConfig(opt);
  sim::TuneOptions t;
  t.sweeps = opt.sweeps;
  t.seeds = seedsOr(opt, {1, 2});
  t.trajectories = trajectoriesOf(opt);
  const sim::TuneResult r = sim::tuneWeights(cfg, t, [&](const std::string& line) {
    if (!opt.quiet) std::cerr << line << "\n";
  });
  config::Writer w;
  r.best.write(w.child("mpc"));
  std::ostringstream head;
  head << "ommpc tune: cost " << r.initialCost << " -> " << r.bestCost << " in " << r.evaluations
       << " evaluations (seeds " << seedList(t.seeds) << ", plant " << toString(cfg.plant) << ")";
  const std::string yaml = w.str(head.str());
  if (!opt.out.empty()) io::writeFileAtomic(opt.out, yaml);
  std::cout << yaml;
  return 0;
}

int runAblation(const StudyOptions& opt) {
  sim::QuadrotorSimConfig cfg = studyConfig(opt);
  const std::vector<std::uint64_t> seeds = seedsOr(opt, {1, 2, 3, 4, 5});
  const std::vector<std::string> trajs = trajectoriesOf(opt);
  const auto variants = sim::ablationVariants(cfg.mpc);
  std::vector<std::vector<sim::StudyCell>> results;
  for (const auto& v : variants) {
    if (!opt.quiet) std::cerr << "ablation: " << v.name << "\n";
    sim::QuadrotorSimConfig c = cfg;
    c.mpc = v.mpc;
    results.push_back(sim::evaluateController(c, "ommpc", trajs, seeds));
  }
  std::vector<std::string> names;
  for (const auto& v : variants) names.push_back(v.name);
  std::ostringstream md;
  std::ostringstream legend;
  legend << "\nVariants:\n\n";
  for (const auto& v : variants) legend << "- **" << v.name << "**: " << v.description << "\n";
  const std::string floor = floorLine(cfg, seeds);
  md << resultsTable(cfg.plant, seeds, names, results) << floor << legend.str();
  if (!opt.out.empty()) io::writeFileAtomic(opt.out, md.str());
  std::cout << terminalTable("variant", cfg.plant, seeds, names, results, opt.wide, false) << floor
            << legend.str();
  return 0;
}

int runSeeds(const StudyOptions& opt) {
  const sim::QuadrotorSimConfig cfg = studyConfig(opt);
  const std::vector<std::uint64_t> seeds = seedsOr(opt, {1, 2, 3, 4, 5});
  const std::vector<std::string> trajs = trajectoriesOf(opt);
  // every name checked before anything flies (a typo fails early)
  const std::vector<std::string> ctrls = sim::resolveComparisonControllers(opt.controllers);
  requireDistinct(ctrls, "--controllers");
  std::vector<std::vector<sim::StudyCell>> results;
  for (const auto& c : ctrls) {
    if (!opt.quiet) std::cerr << "study: " << c << "\n";
    results.push_back(sim::evaluateController(cfg, c, trajs, seeds));
  }
  std::ostringstream out;
  if (opt.json) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const auto& r : results)
      for (const auto& c : r)
        a.push_back({{"controller", c.controller},
                     {"trajectory", c.trajectory},
                     {"pos_err_mean_m", c.posErrMean},
                     {"att_err_mean_deg", c.attErrMeanDeg},
                     {"runs", c.runs},
                     {"failed_runs", c.failedRuns},
                     {"step_us_p99_max", c.stepUsP99}});
    out << a.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
  } else {
    out << resultsTable(cfg.plant, seeds, ctrls, results) << floorLine(cfg, seeds);
  }
  if (!opt.out.empty()) io::writeFileAtomic(opt.out, out.str());
  std::cout << (opt.json ? out.str()
                         : terminalTable("controller", cfg.plant, seeds, ctrls, results, opt.wide,
                                         true) +
                               floorLine(cfg, seeds));
  return 0;
}

int runIdentify(const IdentifyOptions& opt) {
  const sim::InnerLoopFit f = sim::identifyInnerLoopFile(opt.log, opt.maxDelay);
  std::printf("%-8s %10s %10s %12s %8s\n", "lag", "tau_s", "delay_s", "rms_resid", "samples");
  const auto row = [](const char* n, const sim::LagFit& l) {
    std::printf("%-8s %10.4f %10.4f %12.4g %8d\n", n, l.tau, l.delay, l.rmsResidual, l.samples);
  };
  row("rate", f.rate);
  row("yaw", f.yaw);
  row("thrust", f.thrust);
  if (f.drag.fitted) {
    std::printf("drag     %10.4f %10.4f %10.4f  1/s (body x, y, z; rms %.3g m/s^2, %d samples)\n",
                f.drag.linear[0], f.drag.linear[1], f.drag.linear[2], f.drag.rmsResidual,
                f.drag.samples);
  }
  std::printf("mpc:\n  tau_rate: %.4f\n  tau_thrust: %.4f\n", f.rate.tau, f.thrust.tau);
  if (f.yaw.samples > 0) std::printf("  tau_yaw: %.4f\n", f.yaw.tau);
  if (f.drag.fitted) {
    const double dxy = 0.5 * (f.drag.linear[0] + f.drag.linear[1]);  // the reference: dx = dy
    std::printf("  drag: [%.3f, %.3f, %.3f]\n", dxy, dxy, f.drag.linear[2]);
  }
  return 0;
}

}  // namespace ommpc::app
