#pragma once
/// \file
/// Identification of the inner-loop time constants of models::QuadrotorRateLoop from a flight
/// log (the CSV that `ommpc sim quadrotor --out` writes): the commanded body rate u.w* and
/// collective u.a_T against the measured body rate omega.* and the collective thrust
/// thrust_actual. Model: y' = (c(t − L) − y)/τ with the command delayed by the latency L.
/// Discretized on the log's grid (Δ), y_{k+1} − y_k = β (c_{k−d} − y_k) with β = 1 − e^{−Δ/τ}
/// (exact for a piecewise-constant command), so β is the least-squares slope of the increments
/// against (c_{k−d} − y_k), τ = −Δ / ln(1 − β); the delay d (in samples) is the one with the
/// smallest residual over 0..maxDelay. Roll and pitch rates are fitted together (τ_ω), yaw is
/// reported alone.
#include <iosfwd>
#include <string>
#include <vector>

namespace ommpc::sim {

struct LagFit {
  double tau = 0.0;    ///< s
  double delay = 0.0;  ///< s, the best delay on the log's grid
  double rmsResidual = 0.0;
  int samples = 0;  ///< increments used
};

struct InnerLoopFit {
  LagFit rate;    ///< roll and pitch rate together (the τ_ω of the model)
  LagFit yaw;     ///< yaw rate alone
  LagFit thrust;  ///< collective thrust
};

/// One first-order lag with delay from sampled command c and response y on a uniform grid Δ.
/// Throws ConfigError when the excitation is too small to fit (a flat command).
LagFit fitFirstOrderLag(const std::vector<const std::vector<double>*>& commands,
                        const std::vector<const std::vector<double>*>& responses, double dt,
                        int maxDelay);

/// Reads a simulator CSV log (columns t, u.a_T, u.wx, u.wy, u.wz, omega.x, omega.y, omega.z,
/// thrust_actual) and fits the three lags. Errors name the file and line.
/// The CSV is read by reference::parseNumericCsv (quoted fields, any line end, limits).
InnerLoopFit identifyInnerLoop(std::istream& csv, const std::string& name, double maxDelay = 0.05);
/// The same for a file (a regular file within reference::CsvLimits; a FIFO is refused).
InnerLoopFit identifyInnerLoopFile(const std::string& path, double maxDelay = 0.05);

}  // namespace ommpc::sim
