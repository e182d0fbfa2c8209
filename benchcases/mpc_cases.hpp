#pragma once
/// \file
/// Full control-step benchmark cases (linearize + build + solve), shared by bench/bench_mpc.cpp
/// and `ommpc bench`.
///
/// quadrotor-step: the quadrotor model (ENU/FLU), the paper's weights (Q = diag(15000×3, 40×3,
///   80×3), R = diag(0.5, 0.6, 0.6, 0.6), P = Q), Δt = 0.01, bounds a_T ∈ [0.5, 39], |ω_i| ≤ 12,
///   along an aggressive reference (a_T^d from 3 to 37 m/s², rates up to 11 rad/s, continuous
///   flips) integrated from the model. The plant is the model plus a random velocity and
///   attitude kick every step, so the controller always has work and input bounds become active.
///   With `iterations` K ≥ 1 the same loop runs the iterated linearization
///   (LinearizeAbout::Plan, SqpSettings::maxIterations = K, tolerance 0: exactly K QPs per step;
///   K = 1 is the real-time iteration); 0 is the paper's linearization along the reference.
/// ugv-size-step: the ground vehicle on sinusoidal hills (n = 3, m = 2), N = 45, Δt = 0.02,
///   Q = P = diag(10, 10, 10), R = diag(0.5, 0.5), 2.4 m/s with a weaving yaw rate.
#include <cstdint>
#include <memory>
#include <vector>

namespace ommpc::bench {

struct StepStats {
  int N = 0;
  int count = 0;
  int failures = 0;  ///< steps whose QP was not solved (safe command used)
  double median_us = 0, p99_us = 0, max_us = 0, mean_us = 0;
  double iters_mean = 0;
  double linearize_us_median = 0, build_us_median = 0, solve_us_median = 0;
  double active_fraction = 0;  ///< steps with at least one input bound active in the plan
};

/// A closed loop advanced one control step at a time; `step()` returns that step's wall time
/// in nanoseconds (the controller call only).
class StepRunner {
 public:
  enum class Kind { Quadrotor, GroundVehicle };
  StepRunner(Kind kind, int N, int maxSteps, std::uint64_t seed = 7, int iterations = 0);
  ~StepRunner();
  StepRunner(const StepRunner&) = delete;
  StepRunner& operator=(const StepRunner&) = delete;
  double step();
  /// Per-step records since construction.
  const std::vector<double>& times() const;
  /// QP iterations of each step since construction.
  const std::vector<double>& iterations() const;
  StepStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

StepStats runQuadrotorStepCase(int N, int steps = 10000, std::uint64_t seed = 7,
                               int iterations = 0);
StepStats runGroundVehicleStepCase(int N, int steps = 10000, std::uint64_t seed = 7);

/// Median, p99 and max of a sample (copies it).
struct Percentiles {
  double median = 0, p99 = 0, max = 0, mean = 0;
};
Percentiles percentiles(std::vector<double> v);

}  // namespace ommpc::bench
