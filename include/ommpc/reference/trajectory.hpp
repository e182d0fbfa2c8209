#pragma once
/// \file
/// Flat outputs of a multirotor and the interface every trajectory implements.
///
/// A trajectory is a function of time t ∈ [0, duration()] returning the flat output: position
/// and its derivatives up to snap, heading and its rate.  Frames: the world frame of the
/// quadrotor model in use (ENU with z up by default, see models::QuadrotorParams).  Outside
/// [0, duration()] a trajectory holds its end points (time is clamped; derivatives are those
/// of the clamped time), so a controller's horizon may look past the end.
#include <Eigen/Core>
#include <memory>
#include <string>

namespace ommpc::reference {

struct FlatOutput {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< position, m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< velocity, m/s
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< acceleration, m/s²
  Eigen::Vector3d j = Eigen::Vector3d::Zero();  ///< jerk, m/s³
  Eigen::Vector3d s = Eigen::Vector3d::Zero();  ///< snap, m/s⁴
  double heading = 0.0;                         ///< ψ, rad (yaw of the body x axis)
  double headingRate = 0.0;                     ///< ψ̇, rad/s
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  /// Library name (e.g. "helix-flips") or the file name for trajectories read from files.
  virtual std::string name() const = 0;
  /// Length in seconds; evaluate() is defined on [0, duration()] and holds outside.
  virtual double duration() const = 0;
  /// Flat output at time t.  Must not allocate (called inside control steps).
  virtual FlatOutput evaluate(double t) const = 0;
};

using TrajectoryPtr = std::shared_ptr<const Trajectory>;

}  // namespace ommpc::reference
