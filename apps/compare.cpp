// `ommpc compare`: every controller on every trajectory, and the report.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "log_files.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/io/files.hpp"
#include "ommpc/reference/flatness.hpp"
#include "ommpc/reference/library.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/compare.hpp"
#include "output.hpp"
#include "plot_scripts.hpp"
#include "replay/replay.hpp"

namespace ommpc::app {

namespace {

// A name as Markdown text: every character Markdown could read as syntax (a link, HTML, emphasis)
// backslash-escaped, so that a trajectory file named "x](javascript:...)" stays text.
std::string markdownText(const std::string& name) {
  std::string o;
  for (const char c : name) {
    if (std::string_view("\\`*_[]()<>").find(c) != std::string_view::npos) o += '\\';
    o += c;
  }
  return o;
}

// The replays as links in report.html: its generator (plot_compare.py) shows report.md's
// "[name](file)" as text (HTML-escaped, ' as &#x27;); that text becomes a link, and a replay not
// mentioned at all gets one in a section of its own.
void linkReplays(const OutputDir& out,
                 const std::vector<std::pair<std::string, std::string>>& replays) {
  const std::string path = out.path("report.html");
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // no report.html (its generator failed: said elsewhere)
  std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto esc = [](const std::string& s) {
    std::string e = replay::htmlEscape(s), o;
    for (const char c : e) {
      if (c == '\'')
        o += "&#x27;";
      else
        o.push_back(c);
    }
    return o;
  };
  std::string list;
  bool changed = false;
  for (const auto& [name, file] : replays) {
    // appended piecewise: "<literal>" + std::string&& trips g++ 12's -Wrestrict
    std::string link("<a href=\""), text("[");
    link.append(esc(file)).append("\">").append(esc(name)).append("</a>");
    text.append(esc(markdownText(name))).append("](").append(esc(file)).append(")");
    const std::size_t at = html.find(text);
    if (at != std::string::npos) {
      html.replace(at, text.size(), link);
      changed = true;
    } else if (html.find("href=\"" + esc(file) + "\"") == std::string::npos) {
      list += "<li>" + link + "</li>";
    }
  }
  if (!list.empty()) {
    const std::string section =
        "<h2>3-D replay</h2><p>Every controller's flight in one scene.</p><ul>" + list + "</ul>";
    const std::size_t at = html.rfind("</body>");
    html.insert(at == std::string::npos ? html.size() : at, section);
    changed = true;
  }
  if (changed) out.write("report.html", html);
}

}  // namespace

int runCompare(const CompareOptions& opt) {
  requireHdf5(opt.hdf5);
  sim::QuadrotorSimConfig cfg =
      opt.config.empty() ? sim::QuadrotorSimConfig{} : sim::QuadrotorSimConfig::load(opt.config);
  if (!opt.plant.empty()) cfg.plant = sim::parsePlantMode(opt.plant);
  if (!opt.seed.empty()) cfg.seed = config::parseSeed(opt.seed, "--seed");
  std::vector<std::string> trajs = opt.trajectories;
  if (trajs.empty()) trajs = reference::trajectoryNames();
  // every name checked before anything flies (a typo fails early)
  const std::vector<std::string> ctrls = sim::resolveComparisonControllers(opt.controllers);
  requireDistinct(ctrls, "--controllers");  // each controller's log is named after it
  const reference::TrajectoryOptions topt = sim::trajectoryOptions(cfg);
  const models::Quadrotor model = sim::vehicleModel(cfg);
  // every trajectory is resolved before anything flies or is written; with --time-scale each is
  // flown at each scale, its reference's limit check off (the report measures the excess)
  const bool scaled = !opt.timeScales.empty();
  for (std::size_t i = 0; i < opt.timeScales.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (opt.timeScales[i] == opt.timeScales[j])
        throw CommandLineError(
            "--time-scale: " + (std::ostringstream() << opt.timeScales[i]).str() + " given twice");
  struct Case {
    reference::TrajectoryPtr traj;
    std::string base;
    double scale;
  };
  std::vector<Case> cases;
  for (const auto& tname : trajs) {
    const reference::TrajectoryPtr t = reference::makeTrajectory(tname, topt);
    if (!scaled) cases.push_back({t, t->name(), 1.0});
    for (double s : opt.timeScales)
      cases.push_back({std::make_shared<const reference::TimeScaled>(t, s), t->name(), s});
  }
  if (opt.replay) replay::requireBundle();  // before anything flies
  cfg.logPrediction = opt.replay;           // each MPC's horizon in the logs, for the replay
  std::vector<std::pair<std::string, std::string>> replays;  // (trajectory, file)
  reference::QuadrotorReference::Options refOptions;
  refOptions.checkLimits = !scaled;
  std::vector<sim::ReferenceDemand> demands;

  OutputDir out(
      opt.out.empty() ? "ommpc-report" : opt.out,
      {"summary.json", "config.yaml", "report.md", "report.html", "limits.csv", "limits.png"});
  io::ensureDirectory(out.path("logs"));
  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  std::vector<sim::ComparisonRow> rows;
  std::vector<std::string> objects, logFiles;
  for (const Case& cs : cases) {
    const reference::TrajectoryPtr& traj = cs.traj;
    const reference::QuadrotorReference ref(traj, model, refOptions);
    if (scaled) demands.push_back(sim::referenceDemand(ref, cs.base, cs.scale));
    const std::string stem = out.uniqueName(traj->name(), "");
    std::vector<std::vector<sim::QuadrotorLogRow>> caseLogs;  // --replay: every controller's
    for (const auto& cname : ctrls) {
      if (tty)
        std::fprintf(stderr, "\r%-14s on %-24s", cname.c_str(), terminalSafe(traj->name()).c_str());
      const auto ctrl = sim::makeComparisonController(cname, cfg, model, traj->name());
      std::vector<sim::QuadrotorLogRow> log;
      sim::ComparisonRow row;
      row.summary = sim::runQuadrotorClosedLoop(cfg, ref, *ctrl, &log);
      row.stem = stem;
      const std::string name = "logs/" + cname + "__" + stem + ".csv";
      logFiles.push_back(writeLog(
          out, name, sim::quadrotorLogTable(log), opt.hdf5,
          {{"trajectory", traj->name()}, {"controller", cname}, {"plant", row.summary.plant}}));
      objects.push_back(jsonWith(sim::comparisonJson(row), "log", name));
      if (opt.replay) caseLogs.push_back(std::move(log));
      rows.push_back(std::move(row));
    }
    if (opt.replay) {  // every controller on this trajectory in one scene: <stem>-replay.html
      replay::QuadrotorInfo info;
      info.trajectory = traj->name();
      info.plant = toString(cfg.plant);
      info.thrustMin = cfg.mpc.thrustMin;
      info.thrustMax = cfg.mpc.thrustMax;
      info.rateMax = cfg.mpc.rateMax;
      info.gravity = model.params().gravity;
      std::vector<replay::QuadrotorRun> runs;
      for (std::size_t i = 0; i < ctrls.size(); ++i) runs.push_back({ctrls[i], &caseLogs[i]});
      const std::string file = stem + "-replay.html";
      out.write(file, replay::quadrotorPage(info, runs));
      replays.emplace_back(traj->name(), file);
    }
  }
  if (tty) std::fprintf(stderr, "\r%60s\r", "");

  const std::string json = jsonArray(objects);
  std::ostringstream c;
  cfg.write(c);
  out.write("config.yaml", c.str());
  std::string report = sim::comparisonMarkdown(rows, toString(cfg.plant), cfg.seed);
  std::string limits;
  if (scaled) {
    limits = sim::limitsMarkdown(demands, model.params(), rows);
    report += "\n" + limits + (opt.noFigures ? "" : "\n![actuator limits](limits.png)\n");
    std::ostringstream csv;
    csv << "controller,trajectory,scale,pos_err_mean_m,pos_err_max_m,failed\n";
    for (const auto& r : rows)
      for (const auto& d : demands)
        if (d.trajectory == r.summary.trajectory)
          csv << r.summary.controller << ',' << d.base << ',' << d.scale << ','
              << r.summary.posErrMean << ',' << r.summary.posErrMax << ',' << r.failed() << '\n';
    out.write("limits.csv", csv.str());
  }
  if (!replays.empty()) {
    report +=
        "\n## 3-D replay\n\nEvery controller's flight in one scene (open in a browser; "
        "docs/replay.md):\n\n";
    for (const auto& [name, file] : replays)
      report += "* [" + markdownText(name) + "](" + file + ")\n";
  }
  out.write("report.md", report);
  if (opt.json) {
    std::cout << json;
  } else {
    // the columns are the keys of comparisonJson (summary.json, --json)
    const std::vector<TableColumn> cols{
        {"controller", "", "", true, true},       {"trajectory", "", "", true, true},
        {"pos_mean", "pos_err_mean_m", "m"},      {"pos_max", "pos_err_max_m", "m"},
        {"att_mean", "att_err_mean_deg", "deg"},  {"att_max", "att_err_max_deg", "deg"},
        {"failed", "failed", "", true, true},     {"step_med", "step_us_median", "us"},
        {"step_p99", "step_us_p99", "us", false}, {"flown", "sim_time_s", "s", false}};
    std::vector<std::vector<std::string>> cells;
    for (const auto& r : rows) {
      const auto& s = r.summary;
      cells.push_back({s.controller, s.trajectory, cellf(s.posErrMean, 4), cellf(s.posErrMax, 4),
                       cellf(s.attErrMeanDeg, 2), cellf(s.attErrMaxDeg, 2),
                       r.failed() ? "yes" : "no", cellf(s.stepUsMedian, 1), cellf(s.stepUsP99, 1),
                       cellf(s.simTime, 2)});
    }
    std::fputs(formatTable(cols, cells, opt.wide).c_str(), stdout);
  }
  if (scaled && !opt.json) std::printf("\n%s", limits.c_str());
  if (!opt.noFigures) {
    if (scaled)
      runPlotScript(out, "plot_limits.py", kPlotLimitsPy, {out.path("limits.csv")},
                    "the actuator-limit figure (--no-figures skips it)");
    std::vector<std::string> args{out.dir()};
    args.insert(args.end(), logFiles.begin(), logFiles.end());
    runPlotScript(out, "plot_compare.py", kPlotComparePy, args,
                  "the figures and report.html (--no-figures skips them)");
  }
  if (!opt.noFigures && !replays.empty()) linkReplays(out, replays);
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
