#pragma once
/// \file
/// The ground-vehicle closed loop of `ommpc sim ugv`: a planar path mapped onto a surface at
/// constant longitudinal speed, the on-manifold MPC on S × SO(2) (50 Hz, N = 45,
/// Q = P = diag(10, 10, 10), R = diag(0.5, 0.5) by default — the paper's Sec. VI-B), and a plant
/// (ideal: the MPC's own model; realistic: speed and yaw-rate lags, lateral slip, localization
/// noise and latency). Leaving the surface's domain ends the run cleanly (reported, never
/// extrapolated).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "ommpc/io/columns.hpp"
#include "ommpc/manifold/surface.hpp"
#include "ommpc/reference/path2d.hpp"
#include "ommpc/sim/run_totals.hpp"
#include "ommpc/sim/ugv_plant.hpp"

namespace ommpc::config {
class Reader;
class Writer;
template <class C>
class Schema;
}  // namespace ommpc::config

namespace ommpc::sim {

/// Section `mpc:` of the ground-vehicle configuration.
struct UgvMpcConfig {
  int horizon = 45;
  double dt = 0.02;
  Eigen::Vector3d q = Eigen::Vector3d(10.0, 10.0, 10.0);
  Eigen::Vector2d r = Eigen::Vector2d(0.5, 0.5);
  Eigen::Vector3d p = Eigen::Vector3d(10.0, 10.0, 10.0);
  bool defect = true;
  bool latencyCompensation = true;
  double speedMin = -1.0, speedMax = 5.0;  ///< bounds on v_x, m/s
  double yawRateMax = 1.5;                 ///< bound on |ω_z|, rad/s
  /// Robot constraints (docs/constraints.md): the lane corridor |lateral offset| ≤ w around the
  /// reference (soft, L1 weight softWeight; 0: hard), and |v_x ω_z| ≤ a_max (hard: its rows
  /// always admit ω_z = 0); 0: none.
  double laneHalfWidth = 0.0;    ///< w, m
  double lateralAccelMax = 0.0;  ///< a_max, m/s²
  double softWeight = 1e4;
  std::string linearize = "auto";  ///< reference | plan | auto (plan with the lane)
  void read(const config::Reader& section);
  void write(config::Writer& w) const;
  void validate() const;
};

/// Surfaces given as files: how to read them (section `surface:`).
struct SurfaceFileConfig {
  double pgmScale = 0.001, pgmOffset = 0.0;  ///< m per count, m
  Eigen::Vector2d pgmOrigin = Eigen::Vector2d(-40.0, -40.0);
  double pgmSpacing = 0.5;  ///< m
  double fitSpacing = 0.5;  ///< point clouds: grid spacing of the ground fit, m
  void read(const config::Reader& section);
  void write(config::Writer& w) const;
};

struct UgvSimConfig {
  PlantMode plant = PlantMode::Realistic;
  std::uint64_t seed = 1;
  double speed = 2.4;  ///< v_x^d, m/s (the paper's), in [kSpeedMin, kSpeedMax]
  static constexpr double kSpeedMin = 0.01, kSpeedMax = 30.0;
  int loops = 1;        ///< laps of a closed path
  double settle = 0.0;  ///< s after the reference's end (it stops dead there)
  double divergeDistance = 5.0;
  UgvPlantParams plantParams{};
  UgvMpcConfig mpc{};
  SurfaceFileConfig surfaceFiles{};
  static UgvSimConfig load(const std::string& path);
  void read(const config::Reader& root);
  void write(std::ostream& os) const;
};
/// The key tables: of UgvMpcConfig (mpc:), SurfaceFileConfig (surface:) and of everything (sim:,
/// mpc:, surface:, plant:), which reads, writes and lists (`ommpc sim ugv --keys`) the file.
const config::Schema<UgvMpcConfig>& ugvMpcSchema();
const config::Schema<SurfaceFileConfig>& surfaceFileSchema();
const config::Schema<UgvSimConfig>& ugvSimSchema();

struct UgvLogRow {
  double t = 0;
  Eigen::Vector3d p, pRef;  ///< 3-D positions on the surface
  double yaw = 0, yawRef = 0;
  double speed = 0;         ///< actual longitudinal speed
  Eigen::Vector2d u, uRef;  ///< command and reference input (v_x, ω_z)
  double posErr = 0, yawErrDeg = 0, speedErr = 0;
  double stepUs = 0;
  int iterations = 0, status = 0;
};

struct UgvSummary : RunTotals {
  std::string surface, path, plant;
  double posErrMean = 0, posErrMax = 0;
  double yawErrMeanDeg = 0, yawErrMaxDeg = 0;
  double speedErrMean = 0;
  /// The largest |lateral offset| from the reference (along its heading's normal), m, and
  /// |v_x ω_z| of the plant, m/s², over the samples.
  double maxLaneOffset = 0, maxLateralAccel = 0;
};

/// A surface by built-in name (plane, slope, hills, saddle, road) or file (.csv elevation grid,
/// .pgm heightmap, .ply / .xyz point cloud fitted to a ground grid).
std::shared_ptr<const SurfaceFunction> makeSurface(const std::string& nameOrFile,
                                                   const SurfaceFileConfig& files = {});
/// A planar path by built-in name (figure-eight, s-curve, road-loop) or CSV file.
std::shared_ptr<const reference::Path2d> makeUgvPath(const std::string& nameOrFile);

UgvSummary runUgvSimulation(const UgvSimConfig& cfg,
                            const std::shared_ptr<const SurfaceFunction>& surface,
                            const std::shared_ptr<const reference::Path2d>& path,
                            std::vector<UgvLogRow>* log = nullptr,
                            const std::function<void(double)>& progress = {});

void writeUgvCsvLog(std::ostream& os, const std::vector<UgvLogRow>& rows);
/// The log's columns with their units (docs/logs.md): what writeUgvCsvLog writes, and the HDF5
/// log.
io::ColumnTable ugvLogTable(const std::vector<UgvLogRow>& rows);
std::string ugvSummaryJson(const UgvSummary& s);

}  // namespace ommpc::sim
