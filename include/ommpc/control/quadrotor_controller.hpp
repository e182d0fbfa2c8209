#pragma once
/// \file
/// The interface every quadrotor controller of the comparison study implements (the on-manifold
/// MPC, the Euler-angle MPC, the attitude-command MPC, the geometric SE(3) controller), so that
/// one closed loop flies any of them on the same plant, trajectory and seed.
///
/// A controller is called every period() seconds with the time and the state estimate (position,
/// velocity, attitude; ENU world / FLU body, as models::Quadrotor) and returns what the plant's
/// body-rate loop takes: collective mass-normalized thrust a_T (m/s²) and body rates ω (rad/s).
/// Controllers whose design has an inner loop (an attitude loop under an MPC that commands
/// attitude) run that loop inside step() at their own rate and recompute the outer loop every
/// few calls.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "ommpc/models/quadrotor.hpp"
#include "ommpc/reference/flatness.hpp"

namespace ommpc::control {

struct ControlOutput {
  models::Quadrotor::Input u = models::Quadrotor::Input::Zero();  ///< (a_T, ω_x, ω_y, ω_z)
  /// False when the controller cannot produce a meaningful command (e.g. an Euler-angle model at
  /// its singularity, a QP that failed); `failure` says why. u is still finite (a safe command).
  bool ok = true;
  std::string failure;
  int iterations = 0;  ///< QP iterations (MPCs), 0 otherwise
};

class QuadrotorController {
 public:
  virtual ~QuadrotorController() = default;
  /// "ommpc", "euler-mpc", "attitude-mpc", "geometric".
  virtual std::string name() const = 0;
  /// Seconds between calls of step() (the controller's natural rate).
  virtual double period() const = 0;
  /// The command for the estimate x at time t.  `ref` is the flatness reference of the
  /// trajectory being flown (sample(t, xd, ud), sampleFull(t) with ω̇ and the flat output).
  virtual ControlOutput step(double t, const models::Quadrotor::Point& x,
                             const reference::QuadrotorReference& ref) = 0;
  /// Forget internal state (warm starts, integrators) before a new run.
  virtual void reset() {}
  /// A controller whose prediction model has states only it knows (the rate-loop and thrust
  /// lags of an inner-loop-aware MPC) predicts its own estimate over the command latency: it
  /// returns true here, the closed loop calls setCommandLatency(L) before a run and hands it the
  /// estimate at the measurement time t (not predicted, not shifted by L). Others get the
  /// estimate predicted over L with the kinematic model at t + L.
  virtual bool compensatesLatency() const { return false; }
  virtual void setCommandLatency(double /*seconds*/) {}
  /// The positions the last step predicted over its horizon (a model-predictive controller's
  /// plan, k = 0..N), for display (the 3-D replay); empty for a controller without a prediction.
  /// Called between steps, outside the timed step; `out` is overwritten.
  virtual void predictedPositions(std::vector<Eigen::Vector3d>& out) const { out.clear(); }
};

using QuadrotorControllerPtr = std::unique_ptr<QuadrotorController>;

}  // namespace ommpc::control
