#pragma once
/// \file
/// Trajectories by name or file: the built-in library (helix-flips, vertical-circle-flips,
/// accelerating-circle, min-snap, hover, step, polynomial) and CSV trajectory files.
#include <string>
#include <vector>

#include "ommpc/models/quadrotor.hpp"
#include "ommpc/reference/trajectory.hpp"

namespace ommpc::reference {

struct TrajectoryOptions {
  std::string waypointFile;           ///< min-snap: waypoints from this CSV (empty: built in)
  models::QuadrotorParams vehicle{};  ///< limits a trajectory file's thrust is checked against
};

/// Every built-in name.
std::vector<std::string> trajectoryNames();
/// "a, b, c".
std::string joinNames(const std::vector<std::string>& names);
/// A built-in trajectory by name, else a CSV trajectory file by path.  ConfigError when it is
/// neither (listing the names) or when the file is malformed (naming file and line).
TrajectoryPtr makeTrajectory(const std::string& nameOrFile, const TrajectoryOptions& options = {});

}  // namespace ommpc::reference
