// `ommpc sim ugv`: the on-manifold MPC driving a ground vehicle along a path on a surface.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/path2d.hpp"
#include "ommpc/sim/ugv_scenario.hpp"
#include "ommpc/surfaces/analytic.hpp"
#include "plot_scripts.hpp"

namespace ommpc::app {

int runSimUgv(const SimUgvOptions& opt) {
  sim::UgvSimConfig cfg =
      opt.config.empty() ? sim::UgvSimConfig{} : sim::UgvSimConfig::load(opt.config);
  if (!opt.plant.empty()) cfg.plant = sim::parsePlantMode(opt.plant);
  if (opt.seed >= 0) cfg.seed = static_cast<std::uint64_t>(opt.seed);
  if (opt.speed > 0) cfg.speed = opt.speed;
  std::string outDir = opt.out;
  if (opt.plot && outDir.empty()) outDir = "ommpc-out";
  if (!outDir.empty()) std::filesystem::create_directories(outDir);

  const auto surface = sim::makeSurface(opt.surface, cfg.surfaceFiles);
  const auto path = sim::makeUgvPath(opt.path);
  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  std::vector<sim::UgvLogRow> log;
  const auto progress = [&](double f) {
    if (tty && f < 1.0)
      std::fprintf(stderr, "\r%s on %s: %3.0f %%", path->name().c_str(), surface->name().c_str(),
                   100.0 * f);
  };
  const sim::UgvSummary s =
      sim::runUgvSimulation(cfg, surface, path, outDir.empty() ? nullptr : &log, progress);
  if (tty) std::fprintf(stderr, "\r%70s\r", "");
  const std::string json = sim::ugvSummaryJson(s) + "\n";
  if (opt.json) {
    std::cout << json;
  } else {
    std::printf("%-14s %-14s %-9s %8s %8s %8s %8s %9s %8s %8s %8s %5s\n", "path", "surface",
                "plant", "pos_mean", "pos_max", "yaw_mean", "yaw_max", "speed_err", "step_med",
                "step_p99", "step_max", "fail");
    std::printf("%-14s %-14s %-9s %8s %8s %8s %8s %9s %8s %8s %8s %5s\n", "", "", "", "m", "m",
                "deg", "deg", "m/s", "us", "us", "us", "");
    std::printf("%-14s %-14s %-9s %8.4f %8.4f %8.3f %8.3f %9.4f %8.1f %8.1f %8.1f %5d%s\n",
                s.path.c_str(), s.surface.c_str(), s.plant.c_str(), s.posErrMean, s.posErrMax,
                s.yawErrMeanDeg, s.yawErrMaxDeg, s.speedErrMean, s.stepUsMedian, s.stepUsP99,
                s.stepUsMax, s.solverFailures, s.diverged ? "  STOPPED" : "");
    if (s.diverged) std::printf("stopped: %s\n", s.divergeReason.c_str());
  }
  if (!outDir.empty()) {
    const std::string stem = outDir + "/" + s.path + "_on_" + s.surface;
    std::ofstream os(stem + ".csv");
    sim::writeUgvCsvLog(os, log);
    // the surface around the path, for the 3-D figure
    std::ofstream hs(stem + "_surface.csv");
    hs << "x,y,z\n";
    const Eigen::AlignedBox2d box = surface->domainBox();
    Eigen::AlignedBox2d area;
    for (const auto& r : log) area.extend(Eigen::Vector2d(r.pRef.x(), r.pRef.y()));
    if (!area.isEmpty()) {
      area.min() = (area.min().array() - 3.0).max(box.min().array());
      area.max() = (area.max().array() + 3.0).min(box.max().array());
      constexpr int n = 60;
      for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
          const Eigen::Vector2d xy =
              area.min() +
              (area.max() - area.min()).cwiseProduct(Eigen::Vector2d(i / double(n), j / double(n)));
          if (surface->contains(xy))
            hs << xy.x() << ',' << xy.y() << ',' << surface->height(xy) << '\n';
        }
      }
    }
    std::ofstream c(outDir + "/config.yaml");
    cfg.write(c);
    std::ofstream j(outDir + "/summary.json");
    j << json;
    os.close();
    hs.close();
    c.close();
    j.close();
    if (!os || !hs || !c || !j) throw Error("cannot write into the output directory " + outDir);
    if (opt.plot) {
      const std::string script = outDir + "/plot_ugv.py";
      {
        std::ofstream ps(script);
        ps << kPlotUgvPy;
        if (!ps) throw Error("cannot write " + script);
      }
      const std::string cmd = "/usr/bin/python3 '" + script + "' '" + stem + ".csv'";
      if (std::system(cmd.c_str()) != 0) {
        throw Error("plotting failed for " + stem +
                    ".csv (needs /usr/bin/python3 with python3-matplotlib: apt-get install "
                    "python3-matplotlib)");
      }
      if (!opt.json) std::printf("figures written to %s\n", outDir.c_str());
    }
  }
  return s.diverged ? 3 : 0;
}

}  // namespace ommpc::app
