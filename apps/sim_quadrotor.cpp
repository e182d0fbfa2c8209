// `ommpc sim quadrotor`: the closed loop of the on-manifold MPC on a simulated quadrotor.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/quadrotor_scenario.hpp"
#include "plot_scripts.hpp"

namespace ommpc::app {

namespace {

void printTable(const std::vector<sim::QuadrotorSummary>& rows) {
  std::printf("%-22s %-9s %8s %8s %8s %8s %8s %8s %8s %7s %8s %8s %8s %8s %5s\n", "trajectory",
              "plant", "pos_mean", "pos_rms", "pos_max", "att_mean", "att_max", "roll", "pitch",
              "thr_max", "rate_max", "step_med", "step_p99", "step_max", "fail");
  std::printf("%-22s %-9s %8s %8s %8s %8s %8s %8s %8s %7s %8s %8s %8s %8s %5s\n", "", "", "m", "m",
              "m", "deg", "deg", "deg", "deg", "g", "deg/s", "us", "us", "us", "");
  for (const auto& s : rows) {
    std::printf(
        "%-22s %-9s %8.4f %8.4f %8.4f %8.2f %8.2f %8.0f %8.0f %7.2f %8.0f %8.1f %8.1f %8.1f "
        "%5d%s\n",
        s.trajectory.c_str(), s.plant.c_str(), s.posErrMean, s.posErrRms, s.posErrMax,
        s.attErrMeanDeg, s.attErrMaxDeg, s.rollTurnDeg, s.pitchTurnDeg, s.maxThrustG, s.maxRateDps,
        s.stepUsMedian, s.stepUsP99, s.stepUsMax, s.solverFailures, s.diverged ? "  DIVERGED" : "");
  }
  for (const auto& s : rows)
    if (s.diverged)
      std::printf("%s: diverged: %s\n", s.trajectory.c_str(), s.divergeReason.c_str());
}

// Warnings on stderr: a trajectory that ends in motion, a step time too close to the period.
void warnAbout(const sim::QuadrotorSummary& s) {
  if (s.finalReferenceSpeed > sim::kEndInMotionSpeed)
    std::fprintf(stderr,
                 "ommpc: warning: trajectory %s ends in motion: its last sample (t = %.3f s) has "
                 "speed %.3f m/s; the held reference then stops dead and the %.2f s after it "
                 "measure the stop, not tracking (metrics span [0, %.3f] s; end the trajectory "
                 "at rest, e.g. with a braking segment)\n",
                 s.trajectory.c_str(), s.trajectoryDuration, s.finalReferenceSpeed,
                 s.metricsEnd - s.trajectoryDuration, s.metricsEnd);
  if (s.controlPeriod > 0.0 && s.stepUsP99 * 1e-6 > 0.5 * s.controlPeriod)
    std::fprintf(stderr,
                 "ommpc: warning: %s: the p99 control step (%.0f us) exceeds 50 %% of the "
                 "control period (%.0f us): lower mpc.rate or mpc.horizon for this machine\n",
                 s.trajectory.c_str(), s.stepUsP99, s.controlPeriod * 1e6);
}

std::string safeFileName(const std::string& name) {
  std::string out = std::filesystem::path(name).stem().string();
  for (char& ch : out)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_')) ch = '_';
  return out.empty() ? "trajectory" : out;
}

}  // namespace

int runSimQuadrotor(const SimQuadrotorOptions& opt) {
  sim::QuadrotorSimConfig cfg =
      opt.config.empty() ? sim::QuadrotorSimConfig{} : sim::QuadrotorSimConfig::load(opt.config);
  if (!opt.plant.empty())
    cfg.plant = opt.plant == "ideal" ? sim::PlantMode::Ideal : sim::PlantMode::Realistic;
  if (opt.seed >= 0) cfg.seed = static_cast<std::uint64_t>(opt.seed);
  std::string outDir = opt.out;
  if (opt.plot && outDir.empty()) outDir = "ommpc-out";
  if (!outDir.empty()) std::filesystem::create_directories(outDir);

  reference::TrajectoryOptions topt = sim::trajectoryOptions(cfg);
  topt.waypointFile = opt.waypoints;

  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  std::vector<sim::QuadrotorSummary> rows;
  std::vector<std::string> logFiles;
  bool anyDiverged = false;
  for (const std::string& name : opt.trajectories) {
    const reference::TrajectoryPtr traj = reference::makeTrajectory(name, topt);
    std::vector<sim::QuadrotorLogRow> log;
    const auto progress = [&](double f) {
      if (tty && f < 1.0) std::fprintf(stderr, "\r%s: %3.0f %%", traj->name().c_str(), 100.0 * f);
    };
    sim::QuadrotorSummary s =
        sim::runQuadrotorSimulation(cfg, traj, outDir.empty() ? nullptr : &log, progress);
    if (tty) std::fprintf(stderr, "\r%60s\r", "");
    anyDiverged = anyDiverged || s.diverged;
    warnAbout(s);
    if (!outDir.empty()) {
      const std::string file = outDir + "/" + safeFileName(traj->name()) + ".csv";
      std::ofstream os(file);
      if (!os) throw Error("cannot write the log file " + file);
      sim::writeCsvLog(os, log);
      logFiles.push_back(file);
    }
    rows.push_back(std::move(s));
  }

  std::ostringstream json;
  if (rows.size() == 1) {
    json << sim::quadrotorSummaryJson(rows.front()) << "\n";
  } else {
    json << "[\n";
    for (std::size_t i = 0; i < rows.size(); ++i)
      json << "  " << sim::quadrotorSummaryJson(rows[i]) << (i + 1 < rows.size() ? ",\n" : "\n");
    json << "]\n";
  }
  if (opt.json)
    std::cout << json.str();
  else
    printTable(rows);

  if (!outDir.empty()) {
    std::ofstream c(outDir + "/config.yaml");
    cfg.write(c);
    std::ofstream j(outDir + "/summary.json");
    j << json.str();
    if (!c || !j) throw Error("cannot write into the output directory " + outDir);
  }
  if (opt.plot) {
    const std::string script = outDir + "/plot_quadrotor.py";
    {
      std::ofstream ps(script);
      ps << kPlotQuadrotorPy;
      if (!ps) throw Error("cannot write " + script);
    }
    for (const std::string& f : logFiles) {
      const std::string cmd = "/usr/bin/python3 '" + script + "' '" + f + "'";
      if (std::system(cmd.c_str()) != 0) {
        throw Error("plotting failed for " + f +
                    " (needs /usr/bin/python3 with python3-matplotlib: apt-get install "
                    "python3-matplotlib)");
      }
    }
    if (!opt.json) std::printf("figures written to %s\n", outDir.c_str());
  }
  return anyDiverged ? 3 : 0;
}

}  // namespace ommpc::app
