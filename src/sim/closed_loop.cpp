#include "ommpc/sim/closed_loop.hpp"

#include <algorithm>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "closed_loop_util.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/sim/quadrotor_plant.hpp"  // kMaxRunSteps

namespace ommpc::sim {

namespace detail {
int runSamples(double duration, double period, const std::string& what, const std::string& hint) {
  const double n = std::ceil(duration / period - 1e-9);
  if (!(n >= 1.0)) throw ConfigError(what + ": the run has no control step");
  if (n > kMaxRunSteps)
    throw ConfigError(what + ": the run would take " + config::Writer::formatDouble(n) +
                      " samples of " + config::Writer::formatDouble(period) +
                      " s, more than the limit of " + config::Writer::formatDouble(kMaxRunSteps) +
                      " (sim::kMaxRunSteps)" + (hint.empty() ? "" : "; " + hint));
  return static_cast<int>(n);
}

int loopSteps(const LoopOptions& opt) {
  if (!(std::isfinite(opt.period) && opt.period > 0.0))
    throw ConfigError("runClosedLoop: the control period must be positive and finite");
  if (!(std::isfinite(opt.duration) && opt.duration > 0.0))
    throw ConfigError("runClosedLoop: the duration must be positive and finite");
  if (!(std::isfinite(opt.samplePeriod) && opt.samplePeriod >= 0.0))
    throw ConfigError("runClosedLoop: the sample period must be finite and >= 0 (0: the period)");
  const int n = runSamples(opt.duration, opt.samplePeriod > 0.0 ? opt.samplePeriod : opt.period,
                           "runClosedLoop");
  if (opt.duration / opt.period > 100.0 * kMaxRunSteps)
    throw ConfigError("runClosedLoop: the run would take " +
                      std::to_string(std::ceil(opt.duration / opt.period)) +
                      " controller calls, more than the limit of 100 sim::kMaxRunSteps");
  return n;
}

void stepTimes(LoopResult& r) {
  r.stepUsMedian = percentile(r.stepUs, 0.5);
  r.stepUsP99 = percentile(r.stepUs, 0.99);
  r.stepUsMax = percentile(r.stepUs, 1.0);
}

std::string atTime(const std::string& why, double t) {
  std::ostringstream msg;
  msg << why << " at t = " << t << " s";
  return msg.str();
}

std::string failureText(double t, const std::string& why) {
  std::ostringstream msg;
  msg << "t = " << t << " s: " << why;
  return msg.str();
}
}  // namespace detail

int LoopResult::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

int LoopResult::require(const std::string& name) const {
  const int c = column(name);
  if (c < 0) throw ConfigError("LoopResult: no column '" + name + "'");
  return c;
}

std::vector<double> LoopResult::series(const std::string& name) const {
  const int c = require(name);
  std::vector<double> v(rows());
  for (std::size_t r = 0; r < v.size(); ++r) v[r] = at(r, c);
  return v;
}

LoopResult::Stats LoopResult::stats(const std::string& name, double fromTime) const {
  const int c = column(name), ct = column("t");
  if (c < 0) throw ConfigError("LoopResult: no column '" + name + "'");
  std::vector<double> v;
  for (std::size_t r = 0; r < rows(); ++r)
    if (ct < 0 || at(r, ct) >= fromTime - 1e-9) v.push_back(at(r, c));
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  s.median = v[v.size() / 2];
  return s;
}

void writeLoopCsv(std::ostream& os, const LoopResult& r) {
  for (std::size_t i = 0; i < r.columns.size(); ++i) os << (i ? "," : "") << r.columns[i];
  os << '\n' << std::setprecision(10);
  const std::size_t w = r.columns.size();
  for (std::size_t k = 0; k < r.rows(); ++k) {
    for (std::size_t i = 0; i < w; ++i) os << (i ? "," : "") << r.values[k * w + i];
    os << '\n';
  }
}

std::string loopSummaryJson(const LoopResult& r) {
  nlohmann::ordered_json o;
  o["robot"] = r.robot;
  o["reference"] = r.reference;
  o["controller"] = r.controller;
  o["plant"] = r.plant;
  for (const std::string& c : r.metricColumns) {
    const LoopResult::Stats s = r.stats(c);
    o[c + "_mean"] = s.mean;
    o[c + "_max"] = s.max;
  }
  o["steps"] = r.rows();
  detail::writeTotals(o, r);
  for (const auto& [k, v] : r.extra) o[k] = v;
  return o.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace ommpc::sim
