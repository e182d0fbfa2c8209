#pragma once
/// \file
/// The comparison study of `ommpc compare`: every controller on every trajectory, on the same
/// plant with the same seed, and the report (Markdown and self-contained HTML).
#include <functional>
#include <string>
#include <vector>

#include "ommpc/control/quadrotor_controller.hpp"
#include "ommpc/reference/flatness.hpp"
#include "ommpc/sim/quadrotor_scenario.hpp"

namespace ommpc::sim {

/// One controller of the comparison: adding a controller is one entry of the registry.
struct ComparisonController {
  std::string name;
  std::string description;
  std::function<control::QuadrotorControllerPtr(const QuadrotorSimConfig&, const models::Quadrotor&,
                                                const std::string& trajectory)>
      make;
};
/// The registry, in report order: ommpc, ommpc-sqp, euler-mpc, attitude-mpc, geometric.
const std::vector<ComparisonController>& comparisonRegistry();
/// The registry's names.
std::vector<std::string> comparisonControllers();
/// The names, each checked against the registry before anything flies (an empty list: all of
/// them). ConfigError naming the unknown one and the known ones.
std::vector<std::string> resolveComparisonControllers(const std::vector<std::string>& names);
/// A controller by name, configured for `trajectory` (ConfigError for unknown names).
control::QuadrotorControllerPtr makeComparisonController(const std::string& name,
                                                         const QuadrotorSimConfig& cfg,
                                                         const models::Quadrotor& model,
                                                         const std::string& trajectory);

struct ComparisonRow {
  QuadrotorSummary summary;
  /// The file stem of this trajectory's figure (`<stem>.png`) and logs; empty:
  /// io::safeFileStem(summary.trajectory).
  std::string stem;
  /// Diverged, or the controller reported that it cannot control (singularity, QP failure).
  bool failed() const { return summary.diverged || summary.solverFailures > 0; }
};

/// One line of the `--json` array: {"controller", "trajectory", "pos_err_mean_m",
/// "att_err_mean_deg", "failed", "step_us_median", ...}.
std::string comparisonJson(const ComparisonRow& row);
/// The report's Markdown: the table, then one figure per trajectory (`<stem>.png`).
std::string comparisonMarkdown(const std::vector<ComparisonRow>& rows, const std::string& plant,
                               std::uint64_t seed);

/// What a reference asks of the vehicle (the actuator-limit study, `ommpc compare
/// --time-scale`): its peak collective thrust a_T^d and body rate max_i |ω^d_i|, sampled every
/// 5 ms.
struct ReferenceDemand {
  std::string trajectory;  ///< the scaled trajectory's name, "<name>@<scale>"
  std::string base;        ///< the library name or file
  double scale = 1.0;
  double peakThrust = 0.0, peakRate = 0.0;
};
ReferenceDemand referenceDemand(const reference::QuadrotorReference& ref, const std::string& base,
                                double scale);
/// The study's Markdown: each scaled trajectory's demand against the vehicle's limits, then the
/// mean / max position error of every controller at every scale (F: failed).
std::string limitsMarkdown(const std::vector<ReferenceDemand>& demands,
                           const models::QuadrotorParams& limits,
                           const std::vector<ComparisonRow>& rows);

}  // namespace ommpc::sim
