#pragma once
/// \file
/// The recovery study of `ommpc sim quadrotor --scenario recovery` (docs/large-errors.md): a
/// quadrotor released in a random state — attitude uniform on SO(3), every n-th trial exactly
/// inverted, body rates, velocity — must reach hover at a target near its start without going
/// below a floor, on the realistic plant. Each controller flies the same seeded trials.
///
/// Start: p_0 = (0, 0, altitude), R_0 uniform on SO(3) (exactly inverted — body z pointing down,
/// a rotation by π about a random horizontal axis — on trials 0, n, 2n, …), ω_0 uniform in the
/// ball of radius `rate`, v_0 uniform in the ball of radius `speed`. Target: p_0 + d with d
/// uniform in the ball of radius `offset`, heading 0, held for `duration` seconds. The floor is
/// z = 0 (`altitude` below the start): a state constraint of the MPCs (mpc.constraints.floor,
/// soft with mpc.constraints.soft_weight) and a failure for everyone.
///
/// A trial succeeds when the vehicle ends within `positionTolerance` of the target at a speed
/// within `speedTolerance`, never went below the floor, did not diverge; its time to recover is
/// the first sample (10 ms) from which it stays within both tolerances to the end.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ommpc/sim/quadrotor_plant.hpp"
#include "ommpc/sim/quadrotor_scenario.hpp"

namespace ommpc::sim {

struct RecoveryOptions {
  int trials = 1000;
  std::uint64_t seed = 1;          ///< of the start states (the plant's noise has sim.seed)
  double duration = 5.0;           ///< s flown per trial
  double altitude = 3.0;           ///< m: start height above the floor z = 0
  double offset = 2.0;             ///< m: the target within this distance of the start
  double speed = 6.0;              ///< m/s: the largest initial speed
  double rate = 10.0;              ///< rad/s: the largest initial body rate
  int invertedEvery = 10;          ///< every n-th trial starts exactly inverted
  double positionTolerance = 0.1;  ///< m
  double speedTolerance = 0.2;     ///< m/s
  void validate() const;           ///< ConfigError naming the option
};

struct RecoveryStart {
  PlantState state;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  bool inverted = false;
};

/// The start and target of trial `trial` (deterministic in options.seed and trial).
RecoveryStart recoveryStart(const RecoveryOptions& options, int trial);

struct RecoveryTrial {
  int trial = 0;
  bool inverted = false;
  bool success = false;
  double recoveryTime = -1.0;  ///< s; −1 when it did not recover
  double altitudeLost = 0.0;   ///< m: start height minus the lowest height (≥ 0)
  bool floorViolated = false;
  bool diverged = false;
  int solverFailures = 0;
  std::string reason;  ///< why it failed (empty on success)
};

/// One trial of one controller (a name of the comparison registry, or "ommpc-reference": the
/// reference-linearized ommpc). `log`: its 10 ms samples.
RecoveryTrial runRecoveryTrial(const QuadrotorSimConfig& cfg, const std::string& controller,
                               const RecoveryOptions& options, int trial,
                               std::vector<QuadrotorLogRow>* log = nullptr);

struct RecoverySummary {
  std::string controller;
  int trials = 0, successes = 0;
  int inverted = 0, invertedSuccesses = 0;
  int floorViolations = 0, diverged = 0, solverFailureTrials = 0;
  double timeMedian = -1.0, timeP95 = -1.0;  ///< s over the successful trials (−1: none)
  double altitudeLostMax = 0.0;              ///< m over all trials
  double successRate() const { return trials ? static_cast<double>(successes) / trials : 0.0; }
};

RecoverySummary summarizeRecovery(const std::string& controller,
                                  const std::vector<RecoveryTrial>& trials);

/// Every controller on every trial, on `threads` worker threads (0: the hardware's); trials and
/// summaries in the order given. `progress(done, total)` is called from the calling thread.
std::vector<RecoverySummary> runRecoveryStudy(
    const QuadrotorSimConfig& cfg, const std::vector<std::string>& controllers,
    const RecoveryOptions& options, std::vector<std::vector<RecoveryTrial>>* trials = nullptr,
    const std::function<void(int, int)>& progress = {}, int threads = 0);

/// The controllers the recovery study knows: the comparison registry and "ommpc-reference".
std::vector<std::string> recoveryControllers();

/// The study's table (Markdown).
std::string recoveryMarkdown(const std::vector<RecoverySummary>& rows,
                             const RecoveryOptions& options, const QuadrotorSimConfig& cfg);
/// One summary as a JSON object.
std::string recoveryJson(const RecoverySummary& s);

}  // namespace ommpc::sim
