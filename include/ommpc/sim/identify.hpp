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
///
/// Rotor drag (when the log has the columns v.x..v.z, R.qw..R.qz): with a = the central
/// difference of v, the residual r = a − g − a_T,actual R e₃ (ENU, g = (0, 0, −9.81)) of the
/// model without drag is −R D Rᵀ v; in the body frame (Rᵀ r)_i = −d_i b_i, b = Rᵀv, so each
/// d_i is a one-parameter least-squares fit, d_i = −Σ (Rᵀr)_i b_i / Σ b_i² (mpc.drag).
#include <array>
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

struct DragFit {
  bool fitted = false;  ///< false: the log lacks v or R (or they do not excite it)
  std::array<double, 3> linear{0, 0, 0};  ///< d_x, d_y, d_z, 1/s
  double rmsResidual = 0.0;               ///< m/s², of the body-frame residual after the fit
  int samples = 0;
};

struct InnerLoopFit {
  LagFit rate;    ///< roll and pitch rate together (the τ_ω of the model)
  LagFit yaw;     ///< yaw rate alone
  LagFit thrust;  ///< collective thrust
  DragFit drag;   ///< linear rotor drag (see the file comment)
};

/// The drag fit of the file comment from sampled t-grid columns (uniform step dt): the
/// velocity v, the attitude quaternion q = (w, x, y, z) and the actual collective thrust.
DragFit fitLinearDrag(const std::vector<std::array<double, 3>>& v,
                      const std::vector<std::array<double, 4>>& q,
                      const std::vector<double>& thrust, double dt, double gravity = 9.81);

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
