// The options of every verb of `ommpc` (the only translation units that include CLI11, header-only
// and ~8 s of compile time per file: this one and main.cpp), the help's layout, the usage
// errors' "did you mean" and the completion scripts.
#include "cli.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <sstream>
#include <string>

#include "../src/util/input.hpp"
#include "../src/util/text.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/path2d.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/compare.hpp"
#include "ommpc/sim/recovery.hpp"
#include "ommpc/sim/slung_load.hpp"
#include "ommpc/sim/ugv_scenario.hpp"
#include "ommpc/surfaces/analytic.hpp"

namespace ommpc::app {

std::size_t helpWidth() {
  std::size_t width = 0;
  if (const char* env = std::getenv("COLUMNS")) {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end != env && *end == '\0' && v > 0) width = static_cast<std::size_t>(v);
  }
  if (width == 0) {
    for (int fd : {STDOUT_FILENO, STDERR_FILENO}) {
      winsize ws{};
      if (::isatty(fd) && ::ioctl(fd, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) {
        width = ws.ws_col;
        break;
      }
    }
  }
  if (width == 0) width = 80;
  return std::clamp<std::size_t>(width, 40, 100);
}

namespace {

// Whether `o` takes a value (CLI11's help and version flags report a type size but no type).
bool takesValue(const CLI::Option* o) {
  return o->get_type_size() != 0 && !o->get_type_name().empty();
}

// `text` wrapped at spaces to lines of at most `width` characters (a longer word stays whole);
// its line breaks kept.
std::string wrapText(const std::string& text, std::size_t width) {
  std::string out;
  std::istringstream lines(text);
  std::string line;
  bool first = true;
  while (std::getline(lines, line)) {
    if (!first) out += '\n';
    first = false;
    std::size_t col = 0;
    std::istringstream words(line);
    std::string w;
    while (words >> w) {
      if (col > 0 && col + 1 + w.size() > width) {
        out += '\n';
        col = 0;
      } else if (col > 0) {
        out += ' ';
        ++col;
      }
      out += w;
      col += w.size();
    }
  }
  return out;
}

// The help's layout: descriptions wrapped to the terminal, the value's name (FILE, DIR, N) next
// to the option, its constraint and default in the description ("[default: 1000]").
class HelpFormatter : public CLI::Formatter {
 public:
  explicit HelpFormatter(std::size_t width) : width_(width) {
    column_width(width >= 90 ? 34 : 30);
    label("SUBCOMMAND", "COMMAND");
    label("SUBCOMMANDS", "COMMANDS");
  }

  std::string make_option_opts(const CLI::Option* opt) const override {
    if (!opt->get_option_text().empty()) return " " + opt->get_option_text();
    std::string out;
    if (opt->get_type_size() != 0) {
      out += " " + valueName(opt);
      if (opt->get_expected_max() == CLI::detail::expected_max_vector_size) out += ",...";
      if (opt->get_required()) out += " (required)";
    }
    return out;
  }

  std::string make_option_desc(const CLI::Option* opt) const override {
    std::string desc = opt->get_description();
    if (takesValue(opt)) {
      const std::string tn = opt->get_type_name();
      const std::size_t colon = tn.find(':');
      std::string lab = valueName(opt), constraint;
      if (colon != std::string::npos) constraint = tn.substr(colon + 1);
      std::string asList = constraint;  // "{ideal,realistic}" -> "ideal|realistic"
      asList.erase(
          std::remove_if(asList.begin(), asList.end(), [](char c) { return c == '{' || c == '}'; }),
          asList.end());
      std::replace(asList.begin(), asList.end(), ',', '|');
      if (!constraint.empty() && constraint != lab && asList != lab) {
        // the constraint before a default written in the description
        const std::size_t at = desc.find(" [default:");
        desc.insert(at == std::string::npos ? desc.size() : at, " (" + constraint + ")");
      }
      const std::string def = opt->get_default_str();
      if (!def.empty() && def != "[]" && def != "{}" && desc.find("[default:") == std::string::npos)
        desc += " [default: " + def + "]";
    }
    // a short "[default: ...]" is not broken across lines
    const char kKeep = '\x1f';
    for (std::size_t at = desc.find("[default:"); at != std::string::npos;
         at = desc.find("[default:", at + 1)) {
      const std::size_t end = desc.find(']', at);
      if (end == std::string::npos || end - at > 30) continue;  // a long one may break
      for (std::size_t i = at; i < end; ++i)
        if (desc[i] == ' ') desc[i] = kKeep;
    }
    std::string wrapped = wrapText(desc, descWidth());
    std::replace(wrapped.begin(), wrapped.end(), kKeep, ' ');
    return wrapped;
  }

  std::string make_subcommand(const CLI::App* sub) const override {
    std::stringstream out;
    CLI::detail::format_help(out, sub->get_display_name(true),
                             wrapText(sub->get_description(), descWidth()), get_column_width());
    return out.str();
  }

  std::string make_description(const CLI::App* app) const override {
    const std::string d = CLI::Formatter::make_description(app);
    return d.empty() ? d : wrapText(d, width_) + "\n";
  }

 private:
  std::size_t descWidth() const {
    return std::max<std::size_t>(20, width_ > get_column_width() ? width_ - get_column_width() : 0);
  }
  static std::string valueName(const CLI::Option* opt) {
    const std::string tn = opt->get_type_name();
    return tn.substr(0, tn.find(':'));
  }
  std::size_t width_;
};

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
      "in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]");
}

// One of `names`, with a "did you mean" (CLI11's member check has none): "--plant: 'idael' is
// not one of ideal, realistic; did you mean 'ideal'?".
CLI::Validator oneOf(const std::vector<std::string>& names) {
  std::string desc;
  for (const std::string& n : names) desc += (desc.empty() ? "{" : ",") + n;
  return CLI::Validator(
      [names](std::string& v) -> std::string {
        if (std::find(names.begin(), names.end(), v) != names.end()) return {};
        return ommpc::detail::quote(v, 60) + " is not one of " + reference::joinNames(names) +
               ommpc::detail::didYouMean(v, names);
      },
      desc + "}");
}

// A seed as config::parseSeed reads it (a non-negative 64-bit integer): checked while parsing,
// so that "--seed abc" is a usage error (exit 2) like any other malformed value.
CLI::Validator seedValue() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          config::parseSeed(text, "seed");
        } catch (const ommpc::ConfigError& e) {
          const std::string m = e.what();
          return m.rfind("seed: ", 0) == 0 ? m.substr(6) : m;
        }
        return {};
      },
      "");
}

const std::vector<std::string> kPlants{"ideal", "realistic"};
const CLI::Range kPositiveInt(1, std::numeric_limits<int>::max());

// Options shared by the closed-loop verbs (sim quadrotor, sim ugv, compare).
template <class Opt>
void addPlantOption(Cli& cli, CLI::App* c, Opt& opt, const char* builtIn = "realistic") {
  CLI::Option* o =
      c->add_option("--plant", opt.plant,
                    std::string("plant model [default: the configuration's sim.plant (built in: ") +
                        builtIn + ")]")
          ->type_name("ideal|realistic")
          ->check(oneOf(kPlants));
  cli.values[o] = kPlants;
}
template <class Opt>
void addSeedOption(CLI::App* c, Opt& opt, const std::string& help) {
  c->add_option("--seed", opt.seed, help + " [default: the configuration's sim.seed]")
      ->type_name("N")
      ->check(seedValue());
}
template <class Opt>
void addConfigOption(CLI::App* c, Opt& opt, const std::string& help) {
  c->add_option("-c,--config", opt.config, help + " [default: the built-in configuration]")
      ->type_name("FILE")
      ->check(CLI::ExistingFile);
}
void addWideFlag(CLI::App* c, bool& wide) {
  c->add_flag("--wide", wide, "every column of the summary table (the default fits 100 columns)");
}
// `plot`: what --plot writes, e.g. "<stem>_tracking.png"; into --out, or ommpc-out/ without it.
template <class Opt>
void addSimOutputFlags(CLI::App* c, Opt& opt, const std::string& plot) {
  c->add_flag("--plot", opt.plot,
              "write PNG figures (" + plot +
                  "; needs python3-matplotlib) into --out [default dir: ommpc-out]");
  c->add_flag("--json", opt.json, "print the summary as JSON instead of a table");
  c->add_flag("-q,--quiet", opt.quiet, "no progress indicator");
}
// --replay: the 3-D replay page (apps/replay.cpp).
void addReplayFlag(CLI::App* c, bool& flag, const std::string& help) {
  c->add_flag("--replay", flag, help);
}
// --hdf5: each log also as an HDF5 file (src/hdf5/, docs/logs.md).
void addHdf5Flag(CLI::App* c, bool& flag) {
  c->add_flag("--hdf5", flag,
              "also write each log as <stem>.h5 (HDF5, one dataset per column, with units; "
              "docs/logs.md)");
}
CLI::Option* addOut(CLI::App* c, std::string& out, const std::string& help,
                    const std::string& type = "DIR") {
  return c->add_option("-o,--out", out, help)->type_name(type);
}

void addCheckCommand(CLI::App& app, CheckOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "check", "check the manifold axioms and the Jacobians G_x, G_f against finite differences");
  c->add_option("--samples", opt.samples, "random points per manifold")
      ->type_name("N")
      ->check(kPositiveInt);
  c->add_option("--seed", opt.seed, "random seed")->type_name("N");
  c->footer(
      "Examples:\n"
      "  ommpc check\n"
      "  ommpc check --samples 200 --seed 7");
}

void addBenchCommand(CLI::App& app, BenchOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "bench", "time the QP solver on the standard family and full control steps, on this machine");
  c->add_flag("--json", opt.json, "print a JSON array instead of a table");
  c->add_option("--qps", opt.qps, "QPs per qp-family case")->type_name("N")->check(kPositiveInt);
  c->add_option("--steps", opt.steps, "control steps per step case")
      ->type_name("N")
      ->check(kPositiveInt);
  c->footer(
      "Examples:\n"
      "  ommpc bench\n"
      "  ommpc bench --qps 200 --steps 1000 --json > bench.json");
}

void addSimQuadrotorCommand(Cli& cli, CLI::App& sim, SimQuadrotorOptions& opt) {
  CLI::App* c = sim.add_subcommand(
      "quadrotor",
      "fly trajectories with the on-manifold MPC (400 Hz, N = 20) on a simulated quadrotor");
  CLI::Option* t =
      c->add_option("-t,--trajectory", opt.trajectories,
                    "library names (" + reference::joinNames(reference::trajectoryNames()) +
                        ") or CSV trajectory files; several allowed (comma-separated or repeated)")
          ->type_name("NAME|FILE")
          ->delimiter(',');
  cli.values[t] = reference::trajectoryNames();
  CLI::Option* sc =
      c->add_option("--scenario", opt.scenario,
                    "recovery: random starts (any attitude, rates, velocity) that must reach "
                    "hover above a floor, every controller on the same trials (instead of -t)")
          ->type_name("recovery")
          ->check(oneOf({"recovery"}));
  cli.values[sc] = {"recovery"};
  c->add_option("--trials", opt.trials, "recovery: number of seeded trials")
      ->type_name("N")
      ->check(CLI::Range(1, 1000000));
  c->add_option("--figure-trial", opt.figureTrial,
                "recovery: the trial whose flights --out logs and --plot draws (0 is an inverted "
                "start)")
      ->type_name("N")
      ->check(CLI::Range(0, 999999));
  CLI::Option* ctl =
      c->add_option("--controllers", opt.controllers,
                    "recovery: controllers (" + reference::joinNames(sim::recoveryControllers()) +
                        ") [default: all]")
          ->type_name("NAME")
          ->delimiter(',');
  cli.values[ctl] = sim::recoveryControllers();
  c->add_option("--waypoints", opt.waypoints,
                "waypoint CSV file for the min-snap trajectory [default: the built-in waypoints]")
      ->type_name("FILE")
      ->check(CLI::ExistingFile);
  addConfigOption(c, opt, "YAML configuration (sections plant, mpc, sim; see --keys)");
  addPlantOption(cli, c, opt);
  addSeedOption(c, opt, "random seed of the plant's noise");
  c->add_flag("--keys", opt.keys, "list the configuration keys with defaults and ranges, and exit");
  addOut(c, opt.out,
         "write <trajectory>.csv logs, config.yaml (resolved) and summary.json here [default: "
         "no files]");
  addSimOutputFlags(c, opt,
                    "<trajectory>_tracking.png, <trajectory>_timing.png; --scenario recovery: "
                    "recovery_trial<N>.png into ommpc-recovery/ by default");
  addReplayFlag(c, opt.replay,
                "write <trajectory>-replay.html (a 3-D replay of each flight, docs/replay.md) "
                "into --out [default dir: ommpc-out]");
  addHdf5Flag(c, opt.hdf5);
  addWideFlag(c, opt.wide);
  c->footer(
      "Examples:\n"
      "  ommpc sim quadrotor -t helix-flips\n"
      "  ommpc sim quadrotor -t hover,polynomial --plant ideal --json -q\n"
      "  ommpc sim quadrotor -t helix-flips -o out --plot --replay\n"
      "  ommpc sim quadrotor --scenario recovery --trials 100 --controllers ommpc-sqp\n"
      "  ommpc sim quadrotor --keys -c config/recovery.yaml");
}

void addSimUgvCommand(Cli& cli, CLI::App& sim, SimUgvOptions& opt) {
  CLI::App* c = sim.add_subcommand(
      "ugv", "drive a ground vehicle on a curved surface with the on-manifold MPC (50 Hz, N = 45)");
  CLI::Option* s =
      c->add_option("-s,--surface", opt.surface,
                    "plane, slope, hills, saddle, road, or a file: elevation grid "
                    "(.csv, .pgm) or point cloud (.ply, .xyz) (required unless --keys)")
          ->type_name("NAME|FILE");
  cli.values[s] = surfaces::analyticSurfaceNames();
  CLI::Option* p =
      c->add_option("-p,--path", opt.path,
                    "figure-eight, s-curve, road-loop, or a CSV path file (required unless --keys)")
          ->type_name("NAME|FILE");
  cli.values[p] = reference::pathNames();
  c->add_option("--speed", opt.speed,
                "longitudinal speed v_x^d, m/s [default: the configuration's sim.speed]")
      ->type_name("M/S")
      ->check(finiteRange(sim::UgvSimConfig::kSpeedMin, sim::UgvSimConfig::kSpeedMax));
  addConfigOption(c, opt, "YAML configuration (sections plant, mpc, sim, surface; see --keys)");
  addPlantOption(cli, c, opt);
  addSeedOption(c, opt, "random seed");
  c->add_flag("--keys", opt.keys, "list the configuration keys with defaults and ranges, and exit");
  addOut(c, opt.out, "write the CSV log, config.yaml and summary.json here [default: no files]");
  addSimOutputFlags(c, opt, "<path>_on_<surface>_tracking.png");
  addReplayFlag(
      c, opt.replay,
      "write <path>_on_<surface>-replay.html (a 3-D replay on the surface, docs/replay.md) into "
      "--out [default dir: ommpc-out]");
  addHdf5Flag(c, opt.hdf5);
  addWideFlag(c, opt.wide);
  c->footer(
      "Examples:\n"
      "  ommpc sim ugv -s hills -p figure-eight\n"
      "  ommpc sim ugv -s road -p s-curve --plant ideal -o out --plot\n"
      "  ommpc sim ugv -s terrain.ply -p path.csv --speed 1.5\n"
      "  ommpc sim ugv --keys");
}

void addSimPendulumCommand(Cli& cli, CLI::App& sim, SimPendulumOptions& opt) {
  CLI::App* c = sim.add_subcommand("pendulum",
                                   "point a 3-D pendulum (S2 x R3) through both poles with the "
                                   "on-manifold MPC (100 Hz, N = 30)");
  c->add_option("--start-angle", opt.startAngle,
                "initial error from the reference, deg [default: the configuration's "
                "sim.start_angle_deg]")
      ->type_name("DEG")
      ->check(finiteRange(0.0, 180.0));
  addConfigOption(c, opt,
                  "YAML configuration (sections sim, model, reference, mpc, plant; see --keys)");
  addPlantOption(cli, c, opt, "ideal");
  addSeedOption(c, opt, "random seed");
  addOut(c, opt.out, "write the CSV log, config.yaml and summary.json here [default: no files]");
  c->add_flag("--keys", opt.keys, "list the configuration keys with defaults and ranges, and exit");
  addSimOutputFlags(c, opt, "pendulum_tracking.png");
  addWideFlag(c, opt.wide);
  c->footer(
      "Examples:\n"
      "  ommpc sim pendulum --start-angle 179\n"
      "  ommpc sim pendulum --keys\n"
      "  ommpc sim pendulum --plant realistic -o out --plot");
}

void addSimSlungLoadCommand(Cli& cli, CLI::App& sim, SimSlungLoadOptions& opt) {
  CLI::App* c = sim.add_subcommand(
      "slung-load",
      "carry a cable-suspended load (R3 x R3 x SO3 x S2 x R3) with the load-aware on-manifold "
      "MPC and the plain quadrotor MPC that ignores the load (100 Hz)");
  CLI::Option* t =
      c->add_option("-t,--trajectory", opt.trajectory,
                    "the load's trajectory [default: the configuration's sim.trajectory]")
          ->type_name("figure-eight|transfer")
          ->check(oneOf({"figure-eight", "transfer"}));
  cli.values[t] = {"figure-eight", "transfer"};
  CLI::Option* ctl =
      c->add_option("--controllers", opt.controllers, "the controllers to fly [default: both]")
          ->type_name("NAME")
          ->delimiter(',')
          ->check(oneOf(sim::slungLoadControllers()));
  cli.values[ctl] = sim::slungLoadControllers();
  addConfigOption(c, opt,
                  "YAML configuration (sections sim, model, reference, mpc, unaware, plant; see "
                  "--keys)");
  addPlantOption(cli, c, opt, "ideal");
  addSeedOption(c, opt, "random seed");
  addOut(c, opt.out,
         "write slung-load-<controller>.csv, config.yaml and summary.json here [default: no "
         "files]");
  c->add_flag("--keys", opt.keys, "list the configuration keys with defaults and ranges, and exit");
  addSimOutputFlags(c, opt, "slung-load_tracking.png");
  addWideFlag(c, opt.wide);
  c->footer(
      "Examples:\n"
      "  ommpc sim slung-load -t transfer\n"
      "  ommpc sim slung-load --controllers ommpc --plant realistic -o out --plot");
}

void addCompareCommand(Cli& cli, CLI::App& app, CompareOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "compare", "fly every controller on every trajectory and write a report (Markdown + HTML)");
  CLI::Option* t = c->add_option("-t,--trajectories", opt.trajectories,
                                 "library names or CSV trajectory files [default: the whole "
                                 "library]")
                       ->type_name("NAME|FILE")
                       ->delimiter(',');
  cli.values[t] = reference::trajectoryNames();
  CLI::Option* ctl =
      c->add_option("--controllers", opt.controllers,
                    reference::joinNames(sim::comparisonControllers()) + " [default: all]")
          ->type_name("NAME")
          ->delimiter(',');
  cli.values[ctl] = sim::comparisonControllers();
  addConfigOption(c, opt, "YAML configuration (as for sim quadrotor)");
  addPlantOption(cli, c, opt);
  addSeedOption(c, opt, "random seed");
  addOut(c, opt.out,
         "report directory (report.md, report.html, figures, logs) [default: ommpc-report]");
  c->add_option("--time-scale", opt.timeScales,
                "the actuator-limit study: fly each trajectory this many times faster, for each "
                "scale given (e.g. 1.0,1.2,1.4,1.6); the reference's limit check is off and the "
                "report says how far each scaled trajectory exceeds the limits [default: none]")
      ->type_name("S")
      ->delimiter(',')
      ->check(finiteRange(0.25, 4.0));
  c->add_flag("--json", opt.json, "print the table as a JSON array");
  c->add_flag("--no-figures", opt.noFigures,
              "skip the figures and the HTML page (no Python needed)");
  c->add_flag("-q,--quiet", opt.quiet, "no progress indicator");
  addReplayFlag(c, opt.replay,
                "write <trajectory>-replay.html (every controller's flight in one 3-D scene, "
                "docs/replay.md) into --out [default dir: ommpc-report]");
  addHdf5Flag(c, opt.hdf5);
  addWideFlag(c, opt.wide);
  c->footer(
      "Examples:\n"
      "  ommpc compare\n"
      "  ommpc compare -t helix-flips,hover --controllers ommpc,geometric -o report\n"
      "  ommpc compare -t helix-flips --time-scale 1.0,1.2,1.4 --no-figures");
}

void addStudyOptions(Cli& cli, CLI::App* c, StudyOptions& opt, const char* seedsHelp) {
  CLI::Option* t =
      c->add_option("-t,--trajectories", opt.trajectories,
                    "library names or CSV trajectory files [default: the five tracking "
                    "trajectories]")
          ->type_name("NAME|FILE")
          ->delimiter(',');
  cli.values[t] = reference::trajectoryNames();
  addConfigOption(c, opt, "YAML configuration (as for sim quadrotor)");
  addPlantOption(cli, c, opt);
  c->add_option("--seeds", opt.seeds, seedsHelp)
      ->type_name("N")
      ->delimiter(',')
      ->check(seedValue());
  c->add_flag("-q,--quiet", opt.quiet, "no progress lines");
}

void addTuneCommand(Cli& cli, CLI::App& app, StudyOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "tune", "search the MPC's diagonal weights that minimize the mean tracking error");
  addStudyOptions(cli, c, opt, "seeds to average over [default: 1,2]");
  c->add_option("--sweeps", opt.sweeps, "coordinate-search passes over the weight groups")
      ->type_name("N")
      ->check(kPositiveInt);
  addOut(c, opt.out, "write the tuned mpc: section as YAML here [default: standard output]",
         "FILE");
  c->footer(
      "Examples:\n"
      "  ommpc tune -t helix-flips --sweeps 2 -o tuned.yaml\n"
      "  ommpc sim quadrotor -t helix-flips -c tuned.yaml");
}

void addAblationCommand(Cli& cli, CLI::App& app, StudyOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "ablation", "what each piece of the default ommpc buys: variants from the paper's set-up");
  addStudyOptions(cli, c, opt, "seeds to average over [default: 1,2,3,4,5]");
  addOut(c, opt.out, "write the Markdown table here [default: standard output only]", "FILE");
  addWideFlag(c, opt.wide);
  c->footer(
      "Examples:\n"
      "  ommpc ablation\n"
      "  ommpc ablation -t helix-flips --seeds 1,2 -o ablation.md");
}

void addSeedsCommand(Cli& cli, CLI::App& app, StudyOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "study", "every controller's mean errors over trajectories and seeds (Markdown table)");
  addStudyOptions(cli, c, opt, "seeds to average over [default: 1,2,3,4,5]");
  CLI::Option* ctl =
      c->add_option("--controllers", opt.controllers,
                    reference::joinNames(sim::comparisonControllers()) + " [default: all]")
          ->type_name("NAME")
          ->delimiter(',');
  cli.values[ctl] = sim::comparisonControllers();
  c->add_flag("--json", opt.json, "print a JSON array instead of the table");
  addOut(c, opt.out, "write the Markdown table here [default: standard output only]", "FILE");
  addWideFlag(c, opt.wide);
  c->footer(
      "Examples:\n"
      "  ommpc study\n"
      "  ommpc study -t helix-flips,min-snap --controllers ommpc,euler-mpc --seeds 1,2");
}

void addIdentifyCommand(CLI::App& app, IdentifyOptions& opt) {
  CLI::App* c = app.add_subcommand(
      "identify",
      "fit the rate-loop and thrust time constants (mpc.tau_rate, mpc.tau_yaw, mpc.tau_thrust) "
      "from a CSV flight log of sim quadrotor --out");
  c->add_option("log", opt.log, "the CSV log")
      ->type_name("LOG.csv")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--max-delay", opt.maxDelay, "largest command delay searched, s")
      ->type_name("S")
      ->check(finiteRange(0.0, 1.0));
  c->footer(
      "Examples:\n"
      "  ommpc sim quadrotor -t helix-flips -o out\n"
      "  ommpc identify out/helix-flips.csv");
}

const char* const kTopFooter =
    "Run 'ommpc help COMMAND' or 'ommpc COMMAND --help' for a command's options.\n"
    "\n"
    "Examples:\n"
    "  ommpc check\n"
    "  ommpc sim quadrotor -t helix-flips -o out --plot\n"
    "  ommpc sim ugv -s hills -p figure-eight\n"
    "  ommpc compare -o report\n"
    "  source <(ommpc completion bash)\n"
    "\n"
    "Exit codes:\n"
    "  0  success (also --help, --version, help)\n"
    "  1  bad input (configuration, data file, name, value) or a failed run\n"
    "  2  usage error: unknown command or option, missing or malformed value\n"
    "  3  sim: a run diverged or stopped (the summary is still written)\n"
    "  4  an output could not be written (disk, permissions)";
}  // namespace

std::unique_ptr<Cli> makeCli(const std::string& version) {
  auto cli = std::make_unique<Cli>();
  Cli& k = *cli;
  CLI::App& app = k.app;
  app.formatter(std::make_shared<HelpFormatter>(helpWidth()));
  app.option_defaults()->always_capture_default();
  app.set_help_flag("-h,--help", "print this help and exit");
  app.set_version_flag("-V,--version", "ommpc " + version, "print the version and exit");
  app.require_subcommand(0, 1);
  app.footer(kTopFooter);
  addCheckCommand(app, k.check);
  addBenchCommand(app, k.bench);
  k.sim =
      app.add_subcommand("sim", "closed-loop simulations (quadrotor, ugv, pendulum, slung-load)");
  k.sim->require_subcommand(0, 1);
  k.sim->footer(
      "Examples:\n"
      "  ommpc sim quadrotor -t helix-flips\n"
      "  ommpc sim ugv -s hills -p figure-eight");
  addSimQuadrotorCommand(k, *k.sim, k.simQuad);
  addSimUgvCommand(k, *k.sim, k.simUgv);
  addSimPendulumCommand(k, *k.sim, k.simPendulum);
  addSimSlungLoadCommand(k, *k.sim, k.simSlungLoad);
  addCompareCommand(k, app, k.compare);
  addTuneCommand(k, app, k.tune);
  addAblationCommand(k, app, k.ablation);
  addSeedsCommand(k, app, k.study);
  addIdentifyCommand(app, k.identify);
  k.help = app.add_subcommand("help", "print the help of ommpc or of a command");
  k.help->add_option("command", k.helpTopic, "the command, e.g. 'sim quadrotor'")
      ->type_name("COMMAND");
  k.help->footer(
      "Examples:\n"
      "  ommpc help\n"
      "  ommpc help sim quadrotor");
  k.completion = app.add_subcommand("completion", "print a shell completion script (bash or zsh)");
  CLI::Option* sh = k.completion->add_option("shell", k.completionShell, "the shell")
                        ->type_name("bash|zsh")
                        ->required()
                        ->check(oneOf({"bash", "zsh"}));
  k.values[sh] = {"bash", "zsh"};
  // "Commands:" rather than CLI11's "Subcommands:" in every help
  const std::function<void(CLI::App*)> regroup = [&](CLI::App* a) {
    for (CLI::App* sub : a->get_subcommands([](CLI::App*) { return true; })) {
      sub->group("Commands");
      regroup(sub);
    }
  };
  regroup(&app);
  k.completion->footer(
      "Examples:\n"
      "  source <(ommpc completion bash)               # this bash session\n"
      "  ommpc completion bash > ~/.local/share/bash-completion/completions/ommpc\n"
      "  ommpc completion zsh > \"${fpath[1]}/_ommpc\"   # zsh, then restart it");
  return cli;
}

// ---------------------------------------------------------------------------------------------
// Help and usage errors.

namespace {
// "ommpc sim quadrotor" for the command `app`.
std::string commandPath(const CLI::App* app) {
  std::string path;
  for (const CLI::App* a = app; a != nullptr; a = a->get_parent())
    path = a->get_name() + (path.empty() ? "" : " " + path);
  return path;
}
std::vector<const CLI::App*> namedSubcommands(const CLI::App* app) {
  return app->get_subcommands([](const CLI::App* s) { return !s->get_name().empty(); });
}
const CLI::App* findSubcommand(const CLI::App* app, const std::string& name) {
  for (const CLI::App* s : namedSubcommands(app))
    if (s->check_name(name)) return s;
  return nullptr;
}
std::vector<std::string> subcommandNames(const CLI::App* app) {
  std::vector<std::string> names;
  for (const CLI::App* s : namedSubcommands(app)) names.push_back(s->get_name());
  return names;
}
// Every spelling of every option of `app` ("--plant", "-t", ...), positionals left out.
std::vector<std::string> optionNames(const CLI::App* app) {
  std::vector<std::string> names;
  for (const CLI::Option* o : app->get_options()) {
    for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : o->get_snames()) names.push_back("-" + s);
  }
  return names;
}
UsageError unknownCommand(const CLI::App* app, const std::string& word) {
  if (namedSubcommands(app).empty())
    return {"'" + commandPath(app) + "' has no command " + ommpc::detail::quote(word, 60),
            commandPath(app)};
  return {"unknown command " + ommpc::detail::quote(word, 60) +
              ommpc::detail::didYouMean(word, subcommandNames(app)) +
              " (commands: " + reference::joinNames(subcommandNames(app)) + ")",
          commandPath(app)};
}
}  // namespace

std::string helpOf(const CLI::App& app) {
  return app.get_formatter()->make_help(&app, commandPath(&app), CLI::AppFormatMode::Normal);
}

bool commandHelp(const Cli& cli, const std::vector<std::string>& words, std::string& text,
                 UsageError& error) {
  const CLI::App* app = &cli.app;
  for (const std::string& w : words) {
    const CLI::App* sub = findSubcommand(app, w);
    if (sub == nullptr) {
      error = unknownCommand(app, w);
      return false;
    }
    app = sub;
  }
  text = helpOf(*app);
  return true;
}

UsageError explainUsageError(const Cli& cli, const std::vector<std::string>& args,
                             const CLI::Error& e) {
  const CLI::App* app = &cli.app;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--") break;
    if (a.size() > 1 && a[0] == '-' &&
        !(std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.')) {
      // "--name=value", "--name", "-x", "-xVALUE" / "-qx"
      const bool isLong = a.size() > 2 && a[1] == '-';
      const std::string name = isLong ? a.substr(0, a.find('=')) : a.substr(0, 2);
      const CLI::Option* o = app->get_option_no_throw(name);
      if (o == nullptr) {  // a suggestion for a long name only (every short one is 1 edit away)
        std::vector<std::string> longNames = optionNames(app);
        longNames.erase(std::remove_if(longNames.begin(), longNames.end(),
                                       [](const std::string& n) { return n.rfind("--", 0) != 0; }),
                        longNames.end());
        return {"unknown option " + ommpc::detail::quote(name, 60) +
                    (isLong ? ommpc::detail::didYouMean(name, longNames) : std::string()),
                commandPath(app)};
      }
      const bool inlineValue = isLong ? a.find('=') != std::string::npos : a.size() > 2;
      if (takesValue(o) && !inlineValue) ++i;  // its value
      continue;
    }
    if (const CLI::App* sub = findSubcommand(app, a)) {
      app = sub;
      continue;
    }
    // A word that is no subcommand where subcommands are expected and no positional takes it.
    if (!namedSubcommands(app).empty() &&
        app->get_options([](const CLI::Option* o) { return o->get_positional(); }).empty())
      return unknownCommand(app, a);
  }
  // No unknown word: CLI11's own message, for the deepest command named.
  return {e.what(), commandPath(app)};
}

// ---------------------------------------------------------------------------------------------
// Completion scripts: one case per command (its subcommands and options) and one per option
// that takes a value (its known values, files or directories).

namespace {
struct CommandEntry {
  std::string path;                // "ommpc sim quadrotor"
  std::vector<std::string> words;  // subcommands, then options
};
struct ValueEntry {
  std::string path;               // "ommpc sim quadrotor"
  std::vector<std::string> opts;  // "-t", "--trajectory"
  std::string kind;               // "values", "file", "dir", "none"
  std::vector<std::string> values;
};

void collect(const Cli& cli, const CLI::App* app, std::vector<CommandEntry>& commands,
             std::vector<ValueEntry>& valueOpts) {
  CommandEntry c{commandPath(app), subcommandNames(app)};
  const std::vector<std::string> opts = optionNames(app);
  c.words.insert(c.words.end(), opts.begin(), opts.end());
  for (const CLI::Option* o : app->get_options()) {
    if (!takesValue(o)) continue;
    ValueEntry v;
    v.path = c.path;
    for (const std::string& l : o->get_lnames()) v.opts.push_back("--" + l);
    for (const std::string& s : o->get_snames()) v.opts.push_back("-" + s);
    const std::string type = o->get_type_name();
    if (const auto it = cli.values.find(o); it != cli.values.end()) {
      v.kind = "values";
      v.values = it->second;
      if (type.find("FILE") != std::string::npos) v.kind = "values+file";
    } else if (type.rfind("DIR", 0) == 0) {
      v.kind = "dir";
    } else if (type.find("FILE") != std::string::npos || type.find(".csv") != std::string::npos) {
      v.kind = "file";
    } else {
      v.kind = "none";
    }
    if (o->get_positional()) {
      if (app == cli.help) v.values = subcommandNames(&cli.app);  // `ommpc help <TAB>`
      c.words.insert(c.words.end(), v.values.begin(), v.values.end());
      continue;
    }
    valueOpts.push_back(v);
  }
  commands.push_back(c);
  for (const CLI::App* s : namedSubcommands(app)) collect(cli, s, commands, valueOpts);
}

std::string joined(const std::vector<std::string>& v, const char* sep = " ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

// What differs between the shells: the function's head and tail, and how words are offered.
struct ShellSyntax {
  const char* head;  // up to the `case` of the loop over the words before the cursor
  std::string (*offer)(const std::string& words, bool files);
  const char* files;
  const char* dirs;
  const char* tail;  // after the last `esac`
};

// bash: compgen's candidates one a line into COMPREPLY (mapfile, so that a file name with spaces
// stays one candidate), and `compopt -o filenames` where files are offered (bash then quotes
// them and marks directories; it fails outside a completion, hence 2>/dev/null).
std::string bashOffer(const std::string& words, bool files) {
  return std::string(files ? "compopt -o filenames 2>/dev/null; " : "") +
         "mapfile -t COMPREPLY < <(compgen -W \"" + words + "\"" + (files ? " -f" : "") +
         " -- \"$cur\")";
}
std::string zshOffer(const std::string& words, bool files) {
  return "compadd -- " + words + (files ? "; _files" : "");
}

const ShellSyntax kBash{
    "# bash completion for ommpc (generated by 'ommpc completion bash'; docs/cli.md)\n"
    "_ommpc() {\n"
    "  local cur prev cmd i w\n"
    "  COMPREPLY=()\n"
    "  cur=\"${COMP_WORDS[COMP_CWORD]}\"\n"
    "  prev=\"${COMP_WORDS[COMP_CWORD-1]}\"\n"
    "  cmd=ommpc\n"
    "  for ((i = 1; i < COMP_CWORD; i++)); do\n"
    "    w=\"${COMP_WORDS[i]}\"\n",
    bashOffer, "compopt -o filenames 2>/dev/null; mapfile -t COMPREPLY < <(compgen -f -- \"$cur\")",
    "compopt -o filenames 2>/dev/null; mapfile -t COMPREPLY < <(compgen -d -- \"$cur\")",
    "  return 0\n"
    "}\n"
    "complete -o default -F _ommpc ommpc\n"};

const ShellSyntax kZsh{
    "#compdef ommpc\n"
    "# zsh completion for ommpc (generated by 'ommpc completion zsh'; docs/cli.md)\n"
    "_ommpc() {\n"
    "  local cmd=ommpc i w prev=\"${words[CURRENT-1]}\"\n"
    "  for ((i = 2; i < CURRENT; i++)); do\n"
    "    w=\"${words[i]}\"\n",
    zshOffer, "_files", "_files -/",
    "}\n"
    "if [ \"$funcstack[1]\" = \"_ommpc\" ]; then\n"
    "  _ommpc \"$@\"\n"
    "else\n"
    "  compdef _ommpc ommpc\n"
    "fi\n"};

// The script: the command named by the words before the cursor, then the values of the option
// before the cursor, else that command's subcommands and options.
std::string shellScript(const ShellSyntax& sh, const std::vector<CommandEntry>& commands,
                        const std::vector<ValueEntry>& valueOpts) {
  std::ostringstream o;
  o << sh.head << "    case \"$cmd $w\" in\n";
  for (const auto& c : commands)
    if (c.path != "ommpc") o << "      \"" << c.path << "\") cmd=\"$cmd $w\" ;;\n";
  o << "    esac\n"
       "  done\n"
       "  case \"$cmd $prev\" in\n";
  for (const auto& v : valueOpts) {
    std::vector<std::string> pats;
    for (const auto& n : v.opts) pats.push_back("\"" + v.path + " " + n + "\"");
    o << "    " << joined(pats, "|") << ")\n      ";
    if (v.kind == "values" || v.kind == "values+file")
      o << sh.offer(joined(v.values), v.kind == "values+file");
    else if (v.kind == "file")
      o << sh.files;
    else if (v.kind == "dir")
      o << sh.dirs;
    else
      o << ":";
    o << "\n      return 0 ;;\n";
  }
  o << "  esac\n"
       "  case \"$cmd\" in\n";
  for (const auto& c : commands)
    o << "    \"" << c.path << "\") " << sh.offer(joined(c.words), false) << " ;;\n";
  o << "  esac\n" << sh.tail;
  return o.str();
}

// `ommpc help COMMAND...`: after "help" (and each command named after it) the names of the
// subcommands of the command named so far ("ommpc help sim" -> quadrotor, ugv, ...).
void collectHelp(const CLI::App* app, const std::string& path,
                 std::vector<CommandEntry>& commands) {
  for (const CLI::App* s : namedSubcommands(app)) {
    const std::vector<std::string> subs = subcommandNames(s);
    if (subs.empty()) continue;
    commands.push_back({path + " " + s->get_name(), subs});
    collectHelp(s, path + " " + s->get_name(), commands);
  }
}
}  // namespace

std::string completionScript(const Cli& cli, const std::string& shell) {
  std::vector<CommandEntry> commands;
  std::vector<ValueEntry> valueOpts;
  collect(cli, &cli.app, commands, valueOpts);
  collectHelp(&cli.app, "ommpc help", commands);
  return shellScript(shell == "zsh" ? kZsh : kBash, commands, valueOpts);
}

}  // namespace ommpc::app
