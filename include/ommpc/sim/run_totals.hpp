#pragma once
/// \file run_totals.hpp
/// The part of a closed-loop run's summary that every robot shares (LoopResult,
/// QuadrotorSummary and UgvSummary derive from it; their JSON ends with these keys).
#include <string>

namespace ommpc::sim {

/// What every run reports beside its robot's own scores: the tail of each summary.
struct RunTotals {
  double stepUsMedian = 0.0, stepUsP99 = 0.0, stepUsMax = 0.0;  ///< controller calls, µs
  int solverFailures = 0;    ///< controller steps that reported a failure
  std::string firstFailure;  ///< "t = <s> s: <why>" of the first of them (empty: none)
  bool diverged = false;
  std::string divergeReason;
  double simTime = 0.0, wallTime = 0.0;  ///< s flown, s of wall-clock time
};

}  // namespace ommpc::sim
