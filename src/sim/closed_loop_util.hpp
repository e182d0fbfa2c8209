#pragma once
// Internal helpers shared by the closed loops of src/sim/ (not installed).
#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ommpc/io/columns.hpp"
#include "ommpc/sim/closed_loop.hpp"

namespace ommpc::sim::detail {

/// Linear-interpolated percentile p ∈ [0, 1] of a sample (copied).
inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v.back();
}

/// The samples of period `period` in a run of `duration` s. ConfigError, starting with `what`
/// (the run's subject), when there is none or more than kMaxRunSteps; past the limit the message
/// ends with `hint` (how to shorten the run), when given.
int runSamples(double duration, double period, const std::string& what,
               const std::string& hint = {});

/// The totals as the last keys of a summary: step_us_median/p99/max, solver_failures, diverged,
/// diverge_reason (when diverged), sim_time_s, wall_time_s.
inline void writeTotals(nlohmann::ordered_json& o, const RunTotals& t) {
  o["step_us_median"] = t.stepUsMedian;
  o["step_us_p99"] = t.stepUsP99;
  o["step_us_max"] = t.stepUsMax;
  o["solver_failures"] = t.solverFailures;
  o["diverged"] = t.diverged;
  if (t.diverged) o["diverge_reason"] = t.divergeReason;
  o["sim_time_s"] = t.simTime;
  o["wall_time_s"] = t.wallTime;
}

/// The last columns of every robot's log: solve_us, iterations, status (Row: stepUs,
/// iterations, status).
template <class Row>
void addStepColumns(io::ColumnTable& tab, const std::vector<Row>& rows) {
  tab.addFrom("solve_us", "us", rows, [](const Row& r) { return r.stepUs; });
  tab.addFrom(
      "iterations", "", rows, [](const Row& r) { return r.iterations; }, true);
  tab.addFrom(
      "status", "", rows, [](const Row& r) { return r.status; }, true);
}

}  // namespace ommpc::sim::detail
