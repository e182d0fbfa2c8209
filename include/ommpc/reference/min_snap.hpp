#pragma once
/// \file
/// `min-snap`: the minimum-snap trajectory through waypoints (Mellinger & Kumar, ICRA 2011).
///
/// One polynomial of degree 7 per segment between consecutive waypoints, at rest at both ends
/// (v = a = j = 0), through every waypoint, minimising ∫ ‖d⁴p/dt⁴‖² dt; the interior derivatives
/// are free, so the solution is C⁶ (solved once, at construction, by solveMinSnapSpline).
///
/// Time allocation (waypoints without times):
///  1. each segment gets the rest-to-rest time of a trapezoidal velocity profile over its
///     length L with the limits v_max, a_max: L/v_max + v_max/a_max if L ≥ v_max²/a_max,
///     else 2·sqrt(L/a_max);
///  2. `timeRefinementIterations` steps of projected gradient descent on the snap cost with the
///     total time held fixed (Mellinger & Kumar Sec. IV; the gradient ∂J/∂T_i is exact, by the
///     envelope theorem, at the current solution), each step accepted only when it lowers J;
///  3. all times are scaled by one factor (which leaves the shape of the path unchanged): so
///     that the peak speed and the peak acceleration ‖a‖ meet v_max and a_max, the tighter one
///     with equality (sampled 200 times per segment), or to the given `duration`.
/// Waypoints with times (all of them) are used as given, shifted so the first is at t = 0.
///
/// Heading: constant, through the waypoints' headings, or along the horizontal velocity
/// (HeadingMode); in every case ψ̇ = ψ̈ = ψ⃛ = 0 at both ends.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ommpc/reference/csv_limits.hpp"
#include "ommpc/reference/spline.hpp"
#include "ommpc/reference/trajectory.hpp"

namespace ommpc::reference {

struct Waypoint {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< position, m (world frame)
  std::optional<double> heading;                ///< ψ, rad
  std::optional<double> t;                      ///< time, s
};

enum class HeadingMode {
  /// Waypoints if every waypoint has a heading, otherwise Constant.
  Auto,
  /// ψ = MinSnapParams::heading throughout.
  Constant,
  /// The minimum-snap ψ(t) through the waypoints' headings (each step unwrapped to the shorter
  /// way round, |Δψ| ≤ π), at rest at both ends.  Every waypoint needs a heading.
  Waypoints,
  /// ψ follows the direction of the horizontal velocity: ψ = atan2(v_y, v_x) at 8 points per
  /// segment wherever the horizontal speed is at least a quarter of its peak, and a
  /// minimum-snap ψ(t) through those points (so ψ̇ stays bounded where the speed vanishes,
  /// e.g. at the two ends, where the vehicle is at rest).  Constant when the path is vertical.
  Velocity,
};

struct MinSnapParams {
  /// Waypoints, ≥ 2; empty: defaultMinSnapWaypoints().  Either all or none have a time.
  std::vector<Waypoint> waypoints;
  double maxSpeed = 3.5;              ///< v_max, m/s (time allocation)
  double maxAcceleration = 8.0;       ///< a_max on ‖a‖, m/s² (thrust ≤ g + a_max)
  double duration = 0.0;              ///< > 0: total time, instead of the limits
  int timeRefinementIterations = 20;  ///< gradient steps on the time ratios (0..1000)
  HeadingMode headingMode = HeadingMode::Auto;
  double heading = 0.0;  ///< ψ for HeadingMode::Constant, rad
  std::string name = "min-snap";
  /// Throws ConfigError naming the offending field (and waypoint index).
  void validate() const;
};

/// The built-in course: 7 waypoints in a 4.5 m × 4 m × 1.5 m box, starting and ending at
/// (0, 0, 1) m; with the default limits, peak speed 3.5 m/s or peak ‖a‖ 8 m/s².
std::vector<Waypoint> defaultMinSnapWaypoints();

class MinSnapTrajectory : public Trajectory {
 public:
  explicit MinSnapTrajectory(const MinSnapParams& params = {});
  std::string name() const override { return name_; }
  double duration() const override { return trajectory_->duration(); }
  FlatOutput evaluate(double t) const override { return trajectory_->evaluate(t); }

  /// The waypoints used (the defaults when none were given) and the time of each.
  const std::vector<Waypoint>& waypoints() const { return waypoints_; }
  const std::vector<double>& waypointTimes() const { return times_; }
  /// The polynomial (breaks at the waypoints, and for HeadingMode::Velocity also between them).
  const PiecewisePolynomial& polynomial() const { return trajectory_->polynomial(); }
  /// ∫ ‖snap‖² dt of the position.
  double snapCost() const { return snapCost_; }
  /// Peak speed and peak ‖a‖ (sampled 200 times per segment).
  double peakSpeed() const { return peakSpeed_; }
  double peakAcceleration() const { return peakAcceleration_; }

 private:
  std::string name_;
  std::vector<Waypoint> waypoints_;
  std::vector<double> times_;
  std::shared_ptr<const PolynomialTrajectory> trajectory_;
  double snapCost_ = 0.0;
  double peakSpeed_ = 0.0;
  double peakAcceleration_ = 0.0;
};

/// The min-snap trajectory (a MinSnapTrajectory).  Throws ConfigError on bad parameters.
TrajectoryPtr makeMinSnap(const MinSnapParams& params = {});

/// The position polynomial of degree 7 through the points at the given times (strictly
/// increasing), at rest at both ends, minimising the snap cost; heading channel zero.
PiecewisePolynomial minSnapThrough(const std::vector<Eigen::Vector3d>& points,
                                   const std::vector<double>& times);

/// Waypoints from a CSV file (docs/trajectory-files.md): header `x,y,z` (or p.x,p.y,p.z /
/// px,py,pz) with optional `heading` (alias yaw, psi; rad) and optional `t` (s); one waypoint
/// per line; `#` comments and blank lines are skipped.  Throws ConfigError "file:line: …".
/// (Defined with the other CSV readers, in trajectory_file.cpp.)
std::vector<Waypoint> readWaypointFile(const std::string& path, const CsvLimits& limits = {});
/// The same for the text of a file in memory; `name` stands for the file in messages.
std::vector<Waypoint> parseWaypointCsv(std::string_view text, const std::string& name,
                                       const CsvLimits& limits = {});
/// The min-snap trajectory through the waypoints of a file (`params` give everything else;
/// their waypoints are replaced).  Every problem with the file is a ConfigError naming the file
/// (and the lines) in terms of its contents — e.g. waypoints too close in time for their
/// distance — never an internal function.
TrajectoryPtr readMinSnapFile(const std::string& path, const MinSnapParams& params = {},
                              const CsvLimits& limits = {});
/// readMinSnapFile for the text of a file in memory.
TrajectoryPtr parseMinSnapCsv(std::string_view text, const std::string& name,
                              const MinSnapParams& params = {}, const CsvLimits& limits = {});

}  // namespace ommpc::reference
