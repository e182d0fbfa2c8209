// `ommpc sim quadrotor`: the closed loop of the on-manifold MPC on a simulated quadrotor.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "log_files.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/config/schema.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/quadrotor_scenario.hpp"
#include "ommpc/sim/recovery.hpp"
#include "output.hpp"
#include "plot_scripts.hpp"
#include "replay/replay.hpp"

namespace ommpc::app {

namespace {

// The summary table: the errors, thrust and step time in 100 columns; --wide adds the RMS error,
// the largest rate, the rotation turned about body x and y (roll_turn_deg / pitch_turn_deg: the
// total angle turned, e.g. 720 for two flips, not an attitude) and the median and largest step.
void printTable(const std::vector<sim::QuadrotorSummary>& rows, bool wide) {
  const std::vector<TableColumn> cols{{"trajectory", "", "", true, true},
                                      {"plant", "", "", true, true},
                                      {"pos_mean", "pos_err_mean_m", "m"},
                                      {"pos_rms", "pos_err_rms_m", "m", false},
                                      {"pos_max", "pos_err_max_m", "m"},
                                      {"att_mean", "att_err_mean_deg", "deg"},
                                      {"att_max", "att_err_max_deg", "deg"},
                                      {"x_turn", "roll_turn_deg", "deg", false},
                                      {"y_turn", "pitch_turn_deg", "deg", false},
                                      {"thr_max", "max_thrust_g", "g"},
                                      {"rate_max", "max_rate_dps", "deg/s", false},
                                      {"step_med", "step_us_median", "us", false},
                                      {"step_p99", "step_us_p99", "us"},
                                      {"step_max", "step_us_max", "us", false},
                                      {"fail", "solver_failures", ""},
                                      {"", "", "", true, true}};
  std::vector<std::vector<std::string>> cells;
  for (const auto& s : rows)
    cells.push_back({s.trajectory, s.plant, cellf(s.posErrMean, 4), cellf(s.posErrRms, 4),
                     cellf(s.posErrMax, 4), cellf(s.attErrMeanDeg, 2), cellf(s.attErrMaxDeg, 2),
                     cellf(s.rollTurnDeg, 0), cellf(s.pitchTurnDeg, 0), cellf(s.maxThrustG, 2),
                     cellf(s.maxRateDps, 0), cellf(s.stepUsMedian, 1), cellf(s.stepUsP99, 1),
                     cellf(s.stepUsMax, 1), std::to_string(s.solverFailures),
                     s.diverged ? "DIVERGED" : ""});
  std::fputs(formatTable(cols, cells, wide).c_str(), stdout);
  for (const auto& s : rows)
    if (s.diverged)
      std::printf("%s: diverged: %s\n", terminalSafe(s.trajectory).c_str(),
                  terminalSafe(s.divergeReason).c_str());
}

// Warnings on stderr: a trajectory that ends in motion, a step time too close to the period.
void warnAbout(const sim::QuadrotorSummary& s) {
  const std::string name = terminalSafe(s.trajectory);
  if (s.finalReferenceSpeed > sim::kEndInMotionSpeed)
    std::fprintf(stderr,
                 "ommpc: warning: trajectory %s ends in motion: its last sample (t = %.3f s) has "
                 "speed %.3f m/s; the held reference then stops dead and the %.2f s after it "
                 "measure the stop, not tracking (metrics span [0, %.3f] s; end the trajectory "
                 "at rest, e.g. with a braking segment)\n",
                 name.c_str(), s.trajectoryDuration, s.finalReferenceSpeed,
                 s.metricsEnd - s.trajectoryDuration, s.metricsEnd);
  if (s.controlPeriod > 0.0 && s.stepUsP99 * 1e-6 > 0.5 * s.controlPeriod)
    std::fprintf(stderr,
                 "ommpc: warning: %s: the p99 control step (%.0f us) exceeds 50 %% of the "
                 "control period (%.0f us): lower mpc.rate or mpc.horizon for this machine\n",
                 name.c_str(), s.stepUsP99, s.controlPeriod * 1e6);
}

// `--scenario recovery`: the study's table, per-trial CSV, the inverted trial 0's logs and figure.
int runRecovery(const SimQuadrotorOptions& opt, const sim::QuadrotorSimConfig& cfg) {
  sim::RecoveryOptions ro;
  ro.trials = opt.trials;
  ro.seed = cfg.seed;
  if (opt.figureTrial >= opt.trials)
    throw CommandLineError("--figure-trial " + std::to_string(opt.figureTrial) +
                           " is not among the " + std::to_string(opt.trials) + " trials");
  std::vector<std::string> ctrls = opt.controllers;
  if (ctrls.empty()) ctrls = sim::recoveryControllers();
  for (std::size_t i = 0; i < ctrls.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (ctrls[i] == ctrls[j])
        throw CommandLineError("--controllers: '" + ctrls[i] + "' given twice");
  OutputDir out;
  if (!opt.out.empty() || opt.plot || opt.hdf5)
    out = OutputDir(opt.out.empty() ? "ommpc-recovery" : opt.out,
                    {"summary.json", "config.yaml", "recovery.md", "trials.csv"});
  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  std::vector<std::vector<sim::RecoveryTrial>> trials;
  const auto rows = sim::runRecoveryStudy(cfg, ctrls, ro, &trials, [&](int done, int total) {
    if (tty) std::fprintf(stderr, "\rrecovery: %d / %d trials", done, total);
  });
  if (tty) std::fprintf(stderr, "\r%60s\r", "");
  std::vector<std::string> objects;
  for (const auto& r : rows) objects.push_back(sim::recoveryJson(r));
  const std::string json = jsonArray(objects);
  const std::string md = sim::recoveryMarkdown(rows, ro, cfg);
  if (opt.json)
    std::cout << json;
  else
    std::cout << md;
  if (out.enabled()) {
    std::ostringstream csv;
    csv << "controller,trial,inverted,success,recovery_time_s,altitude_lost_m,below_floor,"
           "diverged,solver_failures,reason\n";
    for (std::size_t c = 0; c < ctrls.size(); ++c)
      for (const auto& t : trials[c]) {
        std::string reason = t.reason;
        std::replace(reason.begin(), reason.end(), '"', '\'');
        csv << ctrls[c] << ',' << t.trial << ',' << t.inverted << ',' << t.success << ','
            << t.recoveryTime << ',' << t.altitudeLost << ',' << t.floorViolated << ','
            << t.diverged << ',' << t.solverFailures << ",\"" << reason << "\"\n";
      }
    out.write("trials.csv", csv.str());
    out.write("recovery.md", md);
    // each controller's flight of --figure-trial (trial 0 starts exactly inverted)
    std::vector<std::string> logs;
    const std::string tag = "trial" + std::to_string(opt.figureTrial) + "-";
    for (const auto& c : ctrls) {
      std::vector<sim::QuadrotorLogRow> log;
      sim::runRecoveryTrial(cfg, c, ro, opt.figureTrial, &log);
      logs.push_back(writeLog(out, out.uniqueName(tag + c, ".csv"), sim::quadrotorLogTable(log),
                              opt.hdf5,
                              {{"trajectory", "recovery trial " + std::to_string(opt.figureTrial)},
                               {"controller", c},
                               {"plant", sim::toString(cfg.plant)}}));
    }
    writeRunRecord(out, cfg, json);
    if (opt.plot) {
      runPlotScript(out, "plot_recovery.py", kPlotRecoveryPy, logs, "the recovery figure");
      if (!opt.json) std::printf("figures written to %s\n", out.dir().c_str());
    }
  }
  return kExitOk;
}

}  // namespace

int runSimQuadrotor(const SimQuadrotorOptions& opt) {
  requireHdf5(opt.hdf5);
  sim::QuadrotorSimConfig cfg =
      opt.config.empty() ? sim::QuadrotorSimConfig{} : sim::QuadrotorSimConfig::load(opt.config);
  if (opt.keys) {
    std::cout << sim::quadrotorSimSchema().describe(cfg);
    return kExitOk;
  }
  if (!opt.plant.empty()) cfg.plant = sim::parsePlantMode(opt.plant);
  if (!opt.seed.empty()) cfg.seed = config::parseSeed(opt.seed, "--seed");
  if (opt.scenario == "recovery") {
    if (opt.replay) throw CommandLineError("--replay: not available with --scenario recovery");
    if (!opt.trajectories.empty() || !opt.waypoints.empty())
      throw CommandLineError("--scenario recovery flies its own starts: drop -t / --waypoints");
    return runRecovery(opt, cfg);
  }
  if (opt.trajectories.empty())
    throw CommandLineError("give -t/--trajectory (or --scenario recovery)");
  if (!opt.controllers.empty() || opt.trials != 1000 || opt.figureTrial != 0)
    throw CommandLineError(
        "--controllers, --trials and --figure-trial belong to --scenario recovery");
  if (!opt.waypoints.empty() && std::find(opt.trajectories.begin(), opt.trajectories.end(),
                                          "min-snap") == opt.trajectories.end())
    throw CommandLineError(
        "--waypoints is read by the min-snap trajectory only, which is not among "
        "the chosen trajectories");

  reference::TrajectoryOptions topt = sim::trajectoryOptions(cfg);
  topt.waypointFile = opt.waypoints;
  // every trajectory is resolved (files read, splines solved) before anything flies or is written
  std::vector<reference::TrajectoryPtr> trajectories;
  for (const std::string& name : opt.trajectories)
    trajectories.push_back(reference::makeTrajectory(name, topt));

  if (opt.replay) replay::requireBundle();  // before anything flies
  cfg.logPrediction = opt.replay;           // the MPC's horizon in the log, for the replay
  OutputDir out;
  if (!opt.out.empty() || opt.plot || opt.replay || opt.hdf5)
    out = OutputDir(opt.out.empty() ? "ommpc-out" : opt.out, {"summary.json", "config.yaml"});
  std::vector<std::string> replayFiles;

  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  std::vector<sim::QuadrotorSummary> rows;
  std::vector<std::string> objects, logFiles;
  bool anyDiverged = false;
  for (const reference::TrajectoryPtr& traj : trajectories) {
    std::vector<sim::QuadrotorLogRow> log;
    const auto progress = [&](double f) {
      if (tty && f < 1.0)
        std::fprintf(stderr, "\r%s: %3.0f %%", terminalSafe(traj->name()).c_str(), 100.0 * f);
    };
    sim::QuadrotorSummary s =
        sim::runQuadrotorSimulation(cfg, traj, out.enabled() ? &log : nullptr, progress);
    if (tty) std::fprintf(stderr, "\r%60s\r", "");
    anyDiverged = anyDiverged || s.diverged;
    warnAbout(s);
    std::string object = sim::quadrotorSummaryJson(s);
    if (out.enabled()) {
      const std::string name = out.uniqueName(traj->name(), ".csv");
      logFiles.push_back(writeLog(
          out, name, sim::quadrotorLogTable(log), opt.hdf5,
          {{"trajectory", s.trajectory}, {"controller", s.controller}, {"plant", s.plant}}));
      object = jsonWith(object, "log", name);
      if (opt.replay) {  // <stem>-replay.html beside <stem>.csv
        replay::QuadrotorInfo info;
        info.trajectory = s.trajectory;
        info.plant = s.plant;
        info.controlRate = 1.0 / cfg.mpc.period();
        info.thrustMin = cfg.mpc.thrustMin;
        info.thrustMax = cfg.mpc.thrustMax;
        info.rateMax = cfg.mpc.rateMax;
        info.gravity = sim::vehicleModel(cfg).params().gravity;
        const std::string stem = name.substr(0, name.size() - 4);
        replayFiles.push_back(
            out.write(stem + "-replay.html", replay::quadrotorPage(info, {{s.controller, &log}})));
      }
    }
    objects.push_back(std::move(object));
    rows.push_back(std::move(s));
  }

  const std::string json = rows.size() == 1 ? jsonPretty(objects.front()) : jsonArray(objects);
  if (opt.json)
    std::cout << json;
  else
    printTable(rows, opt.wide);

  writeRunRecord(out, cfg, json);
  if (opt.plot) {
    for (const std::string& f : logFiles)
      runPlotScript(out, "plot_quadrotor.py", kPlotQuadrotorPy, {f}, f);
    if (!opt.json) std::printf("figures written to %s\n", out.dir().c_str());
  }
  if (!opt.json)
    for (const std::string& f : replayFiles) std::printf("replay written to %s\n", f.c_str());
  return anyDiverged ? kExitDiverged : kExitOk;
}

}  // namespace ommpc::app
