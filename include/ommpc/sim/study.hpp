#pragma once
/// \file
/// Studies over many closed-loop runs: a controller's mean errors over trajectories and seeds
/// (what `ommpc compare --seeds`, `ommpc tune` and `ommpc ablation` report), the weight search
/// of `ommpc tune`, and the ablation variants of docs/tracking.md.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ommpc/sim/quadrotor_scenario.hpp"

namespace ommpc::sim {

/// One controller on one trajectory, averaged over seeds.
struct StudyCell {
  std::string trajectory, controller;
  double posErrMean = 0.0, attErrMeanDeg = 0.0;  ///< means over the seeds of the runs' means
  double stepUsP99 = 0.0;                        ///< the largest p99 step time of the runs
  int runs = 0, failedRuns = 0;                  ///< failed: diverged or a controller failure
};

/// `controller` (a comparison name) flown with `cfg` on every trajectory (library names or
/// files) for every seed.
std::vector<StudyCell> evaluateController(const QuadrotorSimConfig& cfg,
                                          const std::string& controller,
                                          const std::vector<std::string>& trajectories,
                                          const std::vector<std::uint64_t>& seeds);

/// The level that the estimate's biases set under the tracking errors: the mean over the seeds
/// of the plant's position bias |b_p| (m) and attitude bias angle |b_θ| (°), drawn once per seed
/// (QuadrotorPlant::estimateBias; zero on the ideal plant). A controller that flies on the
/// estimate holds p + b_p on the reference, so a hover's mean position error is about |b_p| (the
/// velocity and attitude biases move it by a few millimetres either way) and no controller's
/// error on a smooth trajectory falls far below it.
struct BiasFloor {
  double position = 0.0, attitudeDeg = 0.0;
};
BiasFloor estimateBiasFloor(const QuadrotorSimConfig& cfg, const std::vector<std::uint64_t>& seeds);

/// The objective of the weight search: mean over the cells of posErrMean / 1 cm +
/// attErrMeanDeg / 5°, plus 100 per failed run.
double trackingCost(const std::vector<StudyCell>& cells);

struct TuneOptions {
  int sweeps = 3;       ///< passes over every weight group
  double factor = 1.6;  ///< multiplicative step of the first sweep (shrinks by √ per sweep)
  std::vector<std::uint64_t> seeds{1, 2};
  std::vector<std::string> trajectories;  ///< empty: the five tracking trajectories
};

struct TuneResult {
  QuadrotorMpcConfig best;  ///< weights: custom with the best q, r, p, q_inner
  double initialCost = 0.0, bestCost = 0.0;
  int evaluations = 0;
};

/// Coordinate search on the logarithms of the diagonal weights, grouped by axis (position xy /
/// z, velocity xy / z, attitude xy / z, thrust, rate xy / z, and the lag states of the
/// rate-loop model): each group in turn is multiplied and divided by the step, a change is
/// kept when it lowers trackingCost; the step shrinks after each sweep. Starts from the weights
/// `cfg` resolves; P = Q throughout. `log(line)` reports progress.
TuneResult tuneWeights(const QuadrotorSimConfig& cfg, const TuneOptions& opt,
                       const std::function<void(const std::string&)>& log = {});

/// The five trajectories the tracking figures are measured on.
std::vector<std::string> trackingTrajectories();

/// The ablation of docs/tracking.md: the paper's configuration, then one piece added at a time
/// (control rate, midpoint discretization, rate-loop model with its horizon, tuned weights).
struct AblationVariant {
  std::string name, description;
  QuadrotorMpcConfig mpc;
};
std::vector<AblationVariant> ablationVariants(const QuadrotorMpcConfig& tuned);

}  // namespace ommpc::sim
