#pragma once
/// \file
/// The quadrotor's robot constraints as configured (section `mpc.constraints:` of
/// config/quadrotor.yaml, docs/constraints.md): which MPC stage constraints and input-rate limits
/// `ommpc sim quadrotor` builds, and the margins a run reports against them.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "ommpc/models/instances.hpp"
#include "ommpc/models/quadrotor.hpp"
#include "ommpc/models/quadrotor_constraints.hpp"
#include "ommpc/models/quadrotor_motor_constraint.hpp"
#include "ommpc/models/quadrotor_rate_loop.hpp"

namespace ommpc::config {
class Reader;
class Writer;
template <class C>
class Schema;
}  // namespace ommpc::config

namespace ommpc::sim {

struct QuadrotorConstraintConfig {
  double tiltMaxDeg = 0.0;  ///< angle between thrust axis and up, deg (0: none)
  double speedMax = 0.0;    ///< |v|, m/s (0: none)
  bool hasFloor = false;    ///< key `floor`: the lowest altitude z, m (absent: none)
  double floor = 0.0;
  bool hasGeofence = false;  ///< keys `geofence_min`, `geofence_max` (both or none), m
  Eigen::Vector3d geofenceMin = Eigen::Vector3d::Zero(), geofenceMax = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> cylinders;  ///< vertical keep-out cylinders (x, y, radius), m
  std::vector<Eigen::Vector4d> spheres;    ///< keep-out spheres (x, y, z, radius), m
  double margin = 0.0;         ///< added to every keep-out radius in the MPC (not in the report), m
  double softWeight = 1e4;     ///< L1 weight per row and stage (0: hard constraints)
  double thrustRateMax = 0;    ///< |d a_T/dt| of the command, m/s³ (0: none)
  double bodyRateRateMax = 0;  ///< |dω/dt| of the command per axis, rad/s² (0: none)
  /// Key `motor_thrust`: the four motor thrusts of the X mixer inside [thrust_min, thrust_max]
  /// at every stage (rate-loop model only; models/quadrotor_motor_constraint.hpp), with the
  /// vehicle of section `motor` (defaults: the realistic plant's).
  bool motorThrust = false;
  models::MotorThrustParams motor;

  /// Any state constraint (tilt, speed, floor, geofence, obstacles, the motor rows: they
  /// depend on the body rate).
  bool anyState() const;
  bool anyRateLimit() const { return thrustRateMax > 0.0 || bodyRateRateMax > 0.0; }
  /// uRateMax of the MPC (+inf where there is no limit).
  Eigen::Vector4d rateLimit() const;
  void read(const config::Reader& section);
  void write(config::Writer& w) const;
  void validate() const;

  /// The stage constraints for a model with components p, v, R (up along +z: the simulator's
  /// ENU world).
  template <System S>
  std::vector<StageConstraintPtr<S>> build() const;
};
/// The key table of QuadrotorConstraintConfig (section mpc.constraints:).
const config::Schema<QuadrotorConstraintConfig>& quadrotorConstraintSchema();

/// The margins of one true state against the configured constraints (without `margin`).
struct ConstraintMargins {
  double tiltDeg = 0.0;
  double speed = 0.0;
  double clearance = std::numeric_limits<double>::infinity();  ///< to the nearest keep-out
  double floorMargin = std::numeric_limits<double>::infinity();
  double geofenceExcess = 0.0;  ///< distance outside the geofence box (0 inside)
};
ConstraintMargins constraintMargins(const QuadrotorConstraintConfig& c, const Eigen::Vector3d& p,
                                    const Eigen::Vector3d& v, const Eigen::Matrix3d& R);

extern template std::vector<StageConstraintPtr<models::Quadrotor>>
QuadrotorConstraintConfig::build<models::Quadrotor>() const;
extern template std::vector<StageConstraintPtr<models::QuadrotorRateLoop>>
QuadrotorConstraintConfig::build<models::QuadrotorRateLoop>() const;

}  // namespace ommpc::sim
