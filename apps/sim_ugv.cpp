// `ommpc sim ugv`: the on-manifold MPC driving a ground vehicle along a path on a surface.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "log_files.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/config/schema.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/path2d.hpp"
#include "ommpc/sim/ugv_scenario.hpp"
#include "ommpc/surfaces/analytic.hpp"
#include "output.hpp"
#include "plot_scripts.hpp"
#include "replay/replay.hpp"

namespace ommpc::app {

namespace {

// The surface around the path, for the 3-D figure: x,y,z rows of a 61 x 61 grid.
std::string surfaceCsv(const SurfaceFunction& surface, const std::vector<sim::UgvLogRow>& log) {
  std::ostringstream hs;
  hs << "x,y,z\n";
  const Eigen::AlignedBox2d box = surface.domainBox();
  Eigen::AlignedBox2d area;
  for (const auto& r : log) area.extend(Eigen::Vector2d(r.pRef.x(), r.pRef.y()));
  if (area.isEmpty()) return hs.str();
  area.min() = (area.min().array() - 3.0).max(box.min().array());
  area.max() = (area.max().array() + 3.0).min(box.max().array());
  constexpr int n = 60;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector2d xy =
          area.min() +
          (area.max() - area.min()).cwiseProduct(Eigen::Vector2d(i / double(n), j / double(n)));
      if (surface.contains(xy)) hs << xy.x() << ',' << xy.y() << ',' << surface.height(xy) << '\n';
    }
  }
  return hs.str();
}

}  // namespace

int runSimUgv(const SimUgvOptions& opt) {
  requireHdf5(opt.hdf5);
  sim::UgvSimConfig cfg =
      opt.config.empty() ? sim::UgvSimConfig{} : sim::UgvSimConfig::load(opt.config);
  if (opt.keys) {
    std::cout << sim::ugvSimSchema().describe(cfg);
    return kExitOk;
  }
  // -s and -p are not CLI11-required, so that --keys needs neither.
  if (opt.surface.empty()) throw CommandLineError("--surface is required");
  if (opt.path.empty()) throw CommandLineError("--path is required");
  if (!opt.plant.empty()) cfg.plant = sim::parsePlantMode(opt.plant);
  if (!opt.seed.empty()) cfg.seed = config::parseSeed(opt.seed, "--seed");
  if (opt.speed) cfg.speed = *opt.speed;  // range checked by the option (sim.speed's)

  const auto surface = sim::makeSurface(opt.surface, cfg.surfaceFiles);
  const auto path = sim::makeUgvPath(opt.path);
  if (opt.replay) replay::requireBundle();  // before anything drives
  OutputDir out;
  if (!opt.out.empty() || opt.plot || opt.replay || opt.hdf5)
    out = OutputDir(opt.out.empty() ? "ommpc-out" : opt.out, {"summary.json", "config.yaml"});
  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  std::vector<sim::UgvLogRow> log;
  const auto progress = [&](double f) {
    if (tty && f < 1.0)
      std::fprintf(stderr, "\r%s on %s: %3.0f %%", path->name().c_str(), surface->name().c_str(),
                   100.0 * f);
  };
  const sim::UgvSummary s =
      sim::runUgvSimulation(cfg, surface, path, out.enabled() ? &log : nullptr, progress);
  if (tty) std::fprintf(stderr, "\r%70s\r", "");
  std::string json = sim::ugvSummaryJson(s);
  std::string logFile, replayFile;
  if (out.enabled()) {
    const std::string stem =
        out.uniqueName(io::safeFileStem(s.path) + "_on_" + io::safeFileStem(s.surface), "");
    logFile = writeLog(
        out, stem + ".csv", sim::ugvLogTable(log), opt.hdf5,
        {{"path", s.path}, {"surface", s.surface}, {"controller", "ommpc"}, {"plant", s.plant}});
    out.write(stem + "_surface.csv", surfaceCsv(*surface, log));
    if (opt.replay) {  // <stem>-replay.html beside <stem>.csv
      replay::UgvInfo info;
      info.path = s.path;
      info.surface = s.surface;
      info.plant = s.plant;
      info.speedMin = cfg.mpc.speedMin;
      info.speedMax = cfg.mpc.speedMax;
      info.yawRateMax = cfg.mpc.yawRateMax;
      replayFile = out.write(stem + "-replay.html", replay::ugvPage(info, log, *surface));
    }
    json = jsonWith(json, "log", stem + ".csv");
  }
  json = jsonPretty(json);
  if (opt.json) {
    std::cout << json;
  } else {
    const std::vector<TableColumn> cols{{"path", "", "", true, true},
                                        {"surface", "", "", true, true},
                                        {"plant", "", "", true, true},
                                        {"pos_mean", "pos_err_mean_m", "m"},
                                        {"pos_max", "pos_err_max_m", "m"},
                                        {"yaw_mean", "yaw_err_mean_deg", "deg"},
                                        {"yaw_max", "yaw_err_max_deg", "deg"},
                                        {"speed_err", "speed_err_mean_mps", "m/s"},
                                        {"step_med", "step_us_median", "us", false},
                                        {"step_p99", "step_us_p99", "us"},
                                        {"step_max", "step_us_max", "us", false},
                                        {"fail", "solver_failures", ""},
                                        {"", "", "", true, true}};
    std::fputs(
        formatTable(cols,
                    {{s.path, s.surface, s.plant, cellf(s.posErrMean, 4), cellf(s.posErrMax, 4),
                      cellf(s.yawErrMeanDeg, 3), cellf(s.yawErrMaxDeg, 3), cellf(s.speedErrMean, 4),
                      cellf(s.stepUsMedian, 1), cellf(s.stepUsP99, 1), cellf(s.stepUsMax, 1),
                      std::to_string(s.solverFailures), s.diverged ? "STOPPED" : ""}},
                    opt.wide)
            .c_str(),
        stdout);
    if (s.diverged) std::printf("stopped: %s\n", s.divergeReason.c_str());
  }
  writeRunRecord(out, cfg, json);
  if (opt.plot) {
    runPlotScript(out, "plot_ugv.py", kPlotUgvPy, {logFile}, logFile);
    if (!opt.json) std::printf("figures written to %s\n", out.dir().c_str());
  }
  if (!replayFile.empty() && !opt.json) std::printf("replay written to %s\n", replayFile.c_str());
  return s.diverged ? kExitDiverged : kExitOk;
}

}  // namespace ommpc::app
