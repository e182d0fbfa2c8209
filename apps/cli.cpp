// The options of every verb of `ommpc` (the only translation units that include CLI11, header-only
// and ~8 s of compile time per file: this one and main.cpp).
#include "cli.hpp"

#include <cmath>
#include <string>

#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/compare.hpp"
#include "ommpc/sim/recovery.hpp"
#include "ommpc/sim/slung_load.hpp"
#include "ommpc/sim/ugv_scenario.hpp"
#include "ommpc/version.hpp"

namespace ommpc::app {

namespace {
// A finite number in [lo, hi] (CLI::Range lets NaN through).
CLI::Validator finiteRange(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v)) return "expected a number, got '" + text + "'";
        if (!std::isfinite(v) || v < lo || v > hi)
          return "value " + text + " is not a finite number in [" + CLI::detail::to_string(lo) +
                 ", " + CLI::detail::to_string(hi) + "]";
        return {};
      },
      "NUMBER in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]");
}

// Options shared by the closed-loop verbs (sim quadrotor, sim ugv, compare).
template <class Opt>
void addPlantOption(CLI::App* c, Opt& opt) {
  c->add_option("--plant", opt.plant, "plant model (overrides sim.plant)")
      ->check(CLI::IsMember({"ideal", "realistic"}));
}
template <class Opt>
void addSimOutputFlags(CLI::App* c, Opt& opt) {
  c->add_flag("--plot", opt.plot, "write PNG figures (needs python3-matplotlib) into --out");
  c->add_flag("--json", opt.json, "print the summary as JSON instead of a table");
  c->add_flag("-q,--quiet", opt.quiet, "no progress indicator");
}
// --replay: the 3-D replay page (apps/replay.cpp).
void addReplayFlag(CLI::App* c, bool& flag, const std::string& help) {
  c->add_flag("--replay", flag, help);
}
}  // namespace

void addCheckCommand(CLI::App& app, CheckOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "check", "check the manifold axioms and the Jacobians G_x, G_f against finite differences");
  c->add_option("--samples", opt.samples, "random points per manifold")->check(CLI::PositiveNumber);
  c->add_option("--seed", opt.seed, "random seed");
}

void addBenchCommand(CLI::App& app, BenchOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "bench", "time the QP solver on the standard family and full control steps, on this machine");
  c->add_flag("--json", opt.json, "print a JSON array instead of a table");
  c->add_option("--qps", opt.qps, "QPs per qp-family case")->check(CLI::PositiveNumber);
  c->add_option("--steps", opt.steps, "control steps per step case")->check(CLI::PositiveNumber);
}

void addSimQuadrotorCommand(CLI::App& sim, SimQuadrotorOptions& opt) {
  CLI::App* c = sim.add_subcommand(
      "quadrotor",
      "fly trajectories with the on-manifold MPC (100 Hz, N = 8) on a simulated quadrotor");
  c->add_option("-t,--trajectory", opt.trajectories,
                "library names (" + reference::joinNames(reference::trajectoryNames()) +
                    ") or CSV trajectory files; several allowed (comma-separated or repeated)")
      ->delimiter(',');
  c->add_option("--scenario", opt.scenario,
                "recovery: random starts (any attitude, rates, velocity) that must reach hover "
                "above a floor, every controller on the same trials (instead of -t)")
      ->check(CLI::IsMember({"recovery"}));
  c->add_option("--trials", opt.trials, "recovery: number of seeded trials")
      ->check(CLI::Range(1, 1000000));
  c->add_option("--figure-trial", opt.figureTrial,
                "recovery: the trial whose flights --out logs and --plot draws (default 0, an "
                "inverted start)")
      ->check(CLI::Range(0, 999999));
  c->add_option("--controllers", opt.controllers,
                "recovery: controllers (" + reference::joinNames(sim::recoveryControllers()) +
                    "; default: all)")
      ->delimiter(',');
  c->add_option("--waypoints", opt.waypoints, "waypoint CSV file for the min-snap trajectory")
      ->check(CLI::ExistingFile);
  c->add_option("-c,--config", opt.config, "YAML configuration (sections plant, mpc, sim)")
      ->check(CLI::ExistingFile);
  addPlantOption(c, opt);
  c->add_option("--seed", opt.seed, "random seed of the plant's noise (overrides sim.seed)");
  c->add_option("-o,--out", opt.out,
                "write <trajectory>.csv logs, config.yaml (resolved) and summary.json here");
  addSimOutputFlags(c, opt);
  addReplayFlag(c, opt.replay, "write replay.html (a 3-D replay of each flight) into --out");
}

void addSimUgvCommand(CLI::App& sim, SimUgvOptions& opt) {
  CLI::App* c = sim.add_subcommand(
      "ugv", "drive a ground vehicle on a curved surface with the on-manifold MPC (50 Hz, N = 45)");
  c->add_option(
       "-s,--surface", opt.surface,
       "plane, slope, hills, saddle, road, or a file: elevation grid (.csv, .pgm) or point "
       "cloud (.ply, .xyz)")
      ->required();
  c->add_option("-p,--path", opt.path, "figure-eight, s-curve, road-loop, or a CSV path file")
      ->required();
  c->add_option("--speed", opt.speed, "longitudinal speed v_x^d, m/s (overrides sim.speed)")
      ->check(finiteRange(sim::UgvSimConfig::kSpeedMin, sim::UgvSimConfig::kSpeedMax));
  c->add_option("-c,--config", opt.config, "YAML configuration (sections plant, mpc, sim, surface)")
      ->check(CLI::ExistingFile);
  addPlantOption(c, opt);
  c->add_option("--seed", opt.seed, "random seed (overrides sim.seed)");
  c->add_option("-o,--out", opt.out, "write the CSV log, config.yaml and summary.json here");
  addSimOutputFlags(c, opt);
  addReplayFlag(c, opt.replay, "write replay.html (a 3-D replay on the surface) into --out");
}

void addSimPendulumCommand(CLI::App& sim, SimPendulumOptions& opt) {
  CLI::App* c = sim.add_subcommand("pendulum",
                                   "point a 3-D pendulum (S2 x R3) through both poles with the "
                                   "on-manifold MPC (100 Hz, N = 30)");
  c->add_option("--start-angle", opt.startAngle,
                "initial error from the reference, deg (overrides sim.start_angle_deg)")
      ->check(finiteRange(0.0, 180.0));
  c->add_option("-c,--config", opt.config,
                "YAML configuration (sections sim, model, reference, mpc, plant; see --keys)")
      ->check(CLI::ExistingFile);
  addPlantOption(c, opt);
  c->add_option("--seed", opt.seed, "random seed (overrides sim.seed)");
  c->add_option("-o,--out", opt.out, "write the CSV log, config.yaml and summary.json here");
  c->add_flag("--keys", opt.keys, "list the configuration keys with defaults and ranges, and exit");
  addSimOutputFlags(c, opt);
}

void addSimSlungLoadCommand(CLI::App& sim, SimSlungLoadOptions& opt) {
  CLI::App* c = sim.add_subcommand(
      "slung-load",
      "carry a cable-suspended load (R3 x R3 x SO3 x S2 x R3) with the load-aware on-manifold "
      "MPC and the plain quadrotor MPC that ignores the load (100 Hz)");
  c->add_option("-t,--trajectory", opt.trajectory,
                "figure-eight or transfer (overrides sim.trajectory)")
      ->check(CLI::IsMember({"figure-eight", "transfer"}));
  c->add_option("--controllers", opt.controllers,
                reference::joinNames(sim::slungLoadControllers()) + " (default: both)")
      ->delimiter(',')
      ->check(CLI::IsMember(sim::slungLoadControllers()));
  c->add_option("-c,--config", opt.config,
                "YAML configuration (sections sim, model, reference, mpc, unaware, plant; see "
                "--keys)")
      ->check(CLI::ExistingFile);
  addPlantOption(c, opt);
  c->add_option("--seed", opt.seed, "random seed (overrides sim.seed)");
  c->add_option("-o,--out", opt.out,
                "write slung-load-<controller>.csv, config.yaml and summary.json here");
  c->add_flag("--keys", opt.keys, "list the configuration keys with defaults and ranges, and exit");
  addSimOutputFlags(c, opt);
}

void addCompareCommand(CLI::App& app, CompareOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "compare", "fly every controller on every trajectory and write a report (Markdown + HTML)");
  c->add_option("-t,--trajectories", opt.trajectories,
                "library names or CSV trajectory files (default: the whole library)")
      ->delimiter(',');
  c->add_option("--controllers", opt.controllers,
                reference::joinNames(sim::comparisonControllers()) + " (default: all)")
      ->delimiter(',');
  c->add_option("-c,--config", opt.config, "YAML configuration (as for sim quadrotor)")
      ->check(CLI::ExistingFile);
  addPlantOption(c, opt);
  c->add_option("--seed", opt.seed, "random seed (overrides sim.seed)");
  c->add_option("-o,--out", opt.out, "report directory (report.md, report.html, figures, logs)");
  c->add_option("--time-scale", opt.timeScales,
                "the actuator-limit study: fly each trajectory this many times faster, for each "
                "scale given (e.g. 1.0,1.2,1.4,1.6); the reference's limit check is off and the "
                "report says how far each scaled trajectory exceeds the limits")
      ->delimiter(',')
      ->check(finiteRange(0.25, 4.0));
  c->add_flag("--json", opt.json, "print the table as a JSON array");
  c->add_flag("--no-figures", opt.noFigures,
              "skip the figures and the HTML page (no Python needed)");
  c->add_flag("-q,--quiet", opt.quiet, "no progress indicator");
  addReplayFlag(c, opt.replay,
                "write replay.html (every controller's flight in one 3-D scene) into --out");
}

namespace {
void addStudyOptions(CLI::App* c, StudyOptions& opt, const char* seedsHelp) {
  c->add_option("-t,--trajectories", opt.trajectories,
                "library names or CSV trajectory files (default: the five tracking trajectories)")
      ->delimiter(',');
  c->add_option("-c,--config", opt.config, "YAML configuration (as for sim quadrotor)")
      ->check(CLI::ExistingFile);
  addPlantOption(c, opt);
  c->add_option("--seeds", opt.seeds, seedsHelp)->delimiter(',');
  c->add_flag("-q,--quiet", opt.quiet, "no progress lines");
}
}  // namespace

void addTuneCommand(CLI::App& app, StudyOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "tune", "search the MPC's diagonal weights that minimize the mean tracking error");
  addStudyOptions(c, opt, "seeds to average over (default 1,2)");
  c->add_option("--sweeps", opt.sweeps, "coordinate-search passes over the weight groups")
      ->check(CLI::PositiveNumber);
  c->add_option("-o,--out", opt.out, "write the tuned mpc: section as YAML here");
}

void addAblationCommand(CLI::App& app, StudyOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "ablation", "what each piece of the default ommpc buys: variants from the paper's set-up");
  addStudyOptions(c, opt, "seeds to average over (default 1,2,3,4,5)");
  c->add_option("-o,--out", opt.out, "write the Markdown table here");
}

void addSeedsCommand(CLI::App& app, StudyOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "study", "every controller's mean errors over trajectories and seeds (Markdown table)");
  addStudyOptions(c, opt, "seeds to average over (default 1,2,3,4,5)");
  c->add_option("--controllers", opt.controllers,
                reference::joinNames(sim::comparisonControllers()) + " (default: all)")
      ->delimiter(',');
  c->add_flag("--json", opt.json, "print a JSON array instead of the table");
  c->add_option("-o,--out", opt.out, "write the Markdown table here");
}

void addIdentifyCommand(CLI::App& app, IdentifyOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "identify",
      "fit the rate-loop and thrust time constants (mpc.tau_rate, mpc.tau_thrust) "
      "from a CSV flight log of sim quadrotor --out");
  c->add_option("log", opt.log, "the CSV log")->required()->check(CLI::ExistingFile);
  c->add_option("--max-delay", opt.maxDelay, "largest command delay searched, s")
      ->check(finiteRange(0.0, 1.0));
}

std::unique_ptr<Cli> makeCli() {
  auto cli = std::make_unique<Cli>();
  CLI::App& app = cli->app;
  app.set_version_flag("--version", kVersionString);
  app.require_subcommand(1);
  addCheckCommand(app, cli->check);
  addBenchCommand(app, cli->bench);
  cli->sim =
      app.add_subcommand("sim", "closed-loop simulations (quadrotor, ugv, pendulum, slung-load)");
  cli->sim->require_subcommand(1);
  addSimQuadrotorCommand(*cli->sim, cli->simQuad);
  addSimUgvCommand(*cli->sim, cli->simUgv);
  addSimPendulumCommand(*cli->sim, cli->simPendulum);
  addSimSlungLoadCommand(*cli->sim, cli->simSlungLoad);
  addCompareCommand(app, cli->compare);
  addTuneCommand(app, cli->tune);
  addAblationCommand(app, cli->ablation);
  addSeedsCommand(app, cli->study);
  addIdentifyCommand(app, cli->identify);
  return cli;
}

}  // namespace ommpc::app
