// The quadrotor's replay data: vehicles, reference, predicted horizons, plots.
#include <algorithm>
#include <cstdio>

#include "json_util.hpp"
#include "ommpc/errors.hpp"
#include "replay.hpp"

namespace ommpc::app::replay {

namespace {

using detail::push3;
using detail::pushQuat;
using detail::rounded;
using Json = nlohmann::json;
using Log = std::vector<sim::QuadrotorLogRow>;

Json series(const char* label, int vehicle, const Log& log, const std::vector<std::size_t>& idx,
            double (*value)(const sim::QuadrotorLogRow&), double scale, bool dashed = false) {
  Json s{{"label", label}, {"vehicle", vehicle}};
  Json y = Json::array();
  for (const std::size_t i : idx) y.push_back(rounded(value(log[i]), scale));
  s["y"] = std::move(y);
  if (dashed) s["dashed"] = true;
  return s;
}

}  // namespace

std::string quadrotorData(const QuadrotorInfo& info, const std::vector<QuadrotorRun>& runs) {
  if (runs.empty()) throw Error("replay: no run");
  std::size_t longest = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    if (!runs[r].log) throw Error("replay: a run without a log");
    if (runs[r].log->size() > runs[longest].log->size()) longest = r;
  }
  const bool multi = runs.size() > 1;
  Json data;
  data["format"] = 1;
  data["kind"] = "quadrotor";
  data["title"] = info.trajectory;
  std::string sub = multi ? "every controller" : runs.front().controller;
  sub += " \u00b7 " + info.plant + " plant";
  if (info.controlRate > 0) {
    char b[64];
    std::snprintf(b, sizeof b, " \u00b7 control %.0f Hz", info.controlRate);
    sub += b;
  }
  data["subtitle"] = sub;
  data["period"] = sim::kMetricPeriod;
  data["gravity"] = info.gravity;
  data["maxFrames"] = kMaxFrames;

  Json vehicles = Json::array();
  std::vector<std::vector<std::size_t>> frames;
  for (const QuadrotorRun& run : runs) {
    const Log& log = *run.log;
    const std::vector<std::size_t> idx = frameIndices(log.size());
    Json t = Json::array(), p = Json::array(), q = Json::array(), thrust = Json::array();
    Json pred = Json::array();
    bool anyPred = false;
    for (const std::size_t i : idx) {
      const sim::QuadrotorLogRow& r = log[i];
      t.push_back(rounded(r.t, 1e6));
      push3(p, r.p, 1e5);
      pushQuat(q, r.q);
      thrust.push_back(rounded(r.u[0], 1e3));
      Json f = Json::array();
      for (const Eigen::Vector3d& x : r.predicted) push3(f, x, 1e3);
      anyPred = anyPred || !r.predicted.empty();
      pred.push_back(std::move(f));
    }
    Json v{{"name", run.controller}, {"rows", log.size()}, {"t", std::move(t)},
           {"p", std::move(p)},      {"q", std::move(q)},  {"thrust", std::move(thrust)}};
    if (anyPred) v["pred"] = std::move(pred);
    vehicles.push_back(std::move(v));
    frames.push_back(idx);
  }
  data["vehicles"] = std::move(vehicles);

  {
    const Log& log = *runs[longest].log;
    Json t = Json::array(), p = Json::array(), q = Json::array();
    for (const std::size_t i : frames[longest]) {
      t.push_back(rounded(log[i].t, 1e6));
      push3(p, log[i].pRef, 1e5);
      pushQuat(q, log[i].qRef);
    }
    data["reference"] = Json{{"t", std::move(t)}, {"p", std::move(p)}, {"q", std::move(q)}};
  }

  Json posErr{{"title", "position error"}, {"unit", "m"}, {"zero", true}};
  Json attErr{{"title", "attitude error (geodesic)"}, {"unit", "deg"}, {"zero", true}};
  Json thrust{{"title", "thrust command a_T"}, {"unit", "m/s\u00b2"}};
  Json rates{{"title", multi ? "body-rate command max |\u03c9_i|" : "body-rate command \u03c9"},
             {"unit", "rad/s"}};
  if (info.thrustMax > info.thrustMin)
    thrust["bounds"] = Json::array({info.thrustMin, info.thrustMax});
  if (info.rateMax > 0)
    rates["bounds"] =
        multi ? Json::array({info.rateMax}) : Json::array({-info.rateMax, info.rateMax});
  using Row = sim::QuadrotorLogRow;
  const auto pe = [](const Row& x) { return x.posErr; };
  const auto ae = [](const Row& x) { return x.attErrDeg; };
  const auto aT = [](const Row& x) { return x.u[0]; };
  const auto aTRef = [](const Row& x) { return x.uRef[0]; };
  const auto wx = [](const Row& x) { return x.u[1]; };
  const auto wy = [](const Row& x) { return x.u[2]; };
  const auto wz = [](const Row& x) { return x.u[3]; };
  const auto wMax = [](const Row& x) { return x.u.tail<3>().cwiseAbs().maxCoeff(); };
  Json ps = Json::array(), as = Json::array(), ts = Json::array(), ws = Json::array();
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const Log& log = *runs[r].log;
    const auto& idx = frames[r];
    const int v = static_cast<int>(r);
    const char* name = multi ? runs[r].controller.c_str() : "";
    ps.push_back(series(name, v, log, idx, pe, 1e5));
    as.push_back(series(name, v, log, idx, ae, 1e3));
    if (multi) {
      ts.push_back(series(name, v, log, idx, aT, 1e3));
      ws.push_back(series(name, v, log, idx, wMax, 1e4));
    } else {
      ts.push_back(series("command", v, log, idx, aT, 1e3));
      ts.push_back(series("reference", v, log, idx, aTRef, 1e3, true));
      ws.push_back(series("\u03c9_x", v, log, idx, wx, 1e4));
      ws.push_back(series("\u03c9_y", v, log, idx, wy, 1e4));
      ws.push_back(series("\u03c9_z", v, log, idx, wz, 1e4));
    }
  }
  posErr["series"] = std::move(ps);
  attErr["series"] = std::move(as);
  thrust["series"] = std::move(ts);
  rates["series"] = std::move(ws);
  data["plots"] =
      Json::array({std::move(posErr), std::move(attErr), std::move(thrust), std::move(rates)});
  return detail::dumpJson(data);
}

std::string quadrotorPage(const QuadrotorInfo& info, const std::vector<QuadrotorRun>& runs) {
  requireBundle();
  return page(info.trajectory, quadrotorData(info, runs));
}

}  // namespace ommpc::app::replay
