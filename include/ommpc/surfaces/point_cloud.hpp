#pragma once
/// \file point_cloud.hpp
/// Point clouds and the ground surface fitted to them (the paper fits the road surface of its
/// ground-vehicle experiment from a LiDAR map).
///
/// Readers (errors are ConfigError naming the file and line):
///  * ASCII PLY (`loadPly`): `ply`, `format ascii 1.0`, an `element vertex N` with scalar
///    properties `x`, `y`, `z` (any others, list properties and other elements are skipped),
///    `end_header`, then one vertex per line.
///  * XYZ text (`loadXyz`): `x y z` per line (blanks or commas; further columns such as intensity
///    are ignored); '#' starts a comment; blank lines are skipped.
///  Both accept only regular files (a directory, FIFO or device is refused before opening) within
///  PointCloudLimits, a UTF-8 byte order mark and LF, CRLF or CR line ends. In a PLY file every
///  line after the declared elements must be blank (data beyond the vertex count is an error).
///
/// `fitGround` turns a cloud into an `ElevationGrid` (then `GridSurface`, the C² spline of
/// grid.hpp) on nodes origin + (i, j)·spacing over the requested area (default: the cloud's
/// bounding box); each node owns the points within half a spacing of it (its cell):
///  1. per cell, the *lowest supported height*: the lowest z that has at least
///     `cluster_support` points within `cluster_band` above it (isolated spikes below the ground
///     have no support and are skipped);
///  2. cells whose value lies more than `spike_depth` below the median of their 8 neighbours are
///     left out, and the lower envelope E is the morphological opening (minimum, then maximum,
///     over a disc of radius `opening_radius`) of the cell values: it removes objects narrower
///     than 2·opening_radius (cars, vegetation) and keeps planes;
///  3. a point is ground if it lies within [R − cluster_band, R + ground_band] of R, the envelope
///     E at its node extended with E's local slope; a cell with at least `min_points` ground
///     points is measured: its node height is a least-squares quadratic (1, u, v, u², uv, v²:
///     no curvature bias) through the ground points of its 3×3 block of measured cells, refitted
///     after trimming residuals beyond `trim_sigma` robust standard deviations (1.4826 · median
///     absolute residual, at least `noise_floor`);
///  4. holes are filled by the minimum-curvature (discrete thin-plate) interpolant of the
///     measured nodes (exact for planes), provided no node lies farther than max_hole_size / 2
///     from a measured node (the hole size is the diameter of the largest data-free disc);
///     otherwise DomainError reports the coverage and the largest hole and where it is;
///  5. `smoothing_passes` passes of the binomial filter S = (1 2 1)/4 "twiced" (2S − S²) along x
///     and along y: it removes the grid's highest frequency (noise the spline would turn into
///     Hessian noise) while reproducing cubics along each axis, so it adds no curvature bias.
/// The defaults suit roads and rolling terrain sampled at tens of points per m²: ground_band
/// must exceed 3σ (noise) + grade · spacing + κ · opening_radius² / 2 (the opening lowers
/// crests of curvature κ by that much). The fit is least accurate within a cell of the area's
/// edges; ask for an area a little inside the cloud.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "ommpc/surfaces/grid.hpp"

namespace ommpc::surfaces {

/// 3 × N points.
using PointCloud = Eigen::Matrix3Xd;

/// Size limits of the point-cloud readers, checked before the points are stored (a PLY vertex
/// count against maxPoints before anything is allocated), so that a huge or hostile file fails
/// at once with a ConfigError naming the limit. Reading takes about 48 bytes per point. Raise
/// them (the `limits` argument) for larger clouds.
struct PointCloudLimits {
  std::uintmax_t maxBytes = std::uintmax_t{1} << 30;  ///< file size: 1 GiB
  long long maxPoints = 10'000'000;                   ///< points
};

PointCloud loadPly(const std::string& path, const PointCloudLimits& limits = {});
PointCloud loadXyz(const std::string& path, const PointCloudLimits& limits = {});
/// By extension: ".ply" → loadPly, anything else → loadXyz.
PointCloud loadPointCloud(const std::string& path, const PointCloudLimits& limits = {});
/// loadPly and loadXyz for the text of a file in memory; `name` stands for the file in messages.
PointCloud parsePly(std::string_view text, const std::string& name,
                    const PointCloudLimits& limits = {});
PointCloud parseXyz(std::string_view text, const std::string& name,
                    const PointCloudLimits& limits = {});

struct GroundFitParams {
  double spacing = 0.5;                     ///< grid spacing (m)
  std::optional<Eigen::AlignedBox2d> area;  ///< default: the cloud's xy bounding box
  int min_points = 4;                       ///< ground points a cell needs to be measured
  double cluster_band = 0.15;               ///< m, step 1
  int cluster_support = 3;                  ///< points, step 1
  double spike_depth = 0.5;                 ///< m, step 2
  double opening_radius = 1.0;              ///< m, step 2
  double ground_band = 0.3;                 ///< m, step 3
  double trim_sigma = 3.0;                  ///< step 3
  double noise_floor = 0.01;                ///< m, step 3
  double max_hole_size = 3.0;               ///< m, step 4
  int smoothing_passes = 1;                 ///< step 5 (0: none)
  /// Limit on the grid's nodes (area / spacing², checked before anything is allocated; the fit
  /// takes about 1 kB per node): ConfigError beyond it. Raise it for larger maps.
  long long max_cells = 4'000'000;
  SplineEnd end = SplineEnd::NotAKnot;
  void validate() const;
};

struct GroundFitReport {
  long long points_in_area = 0;  ///< points inside the grid's cells
  long long ground_points = 0;   ///< points used for node heights
  long long rejected_above = 0;  ///< above the envelope band (objects, outliers)
  long long rejected_below = 0;  ///< below the lowest supported height (spikes)
  long long trimmed = 0;         ///< removed by the robust plane fits
  int cells = 0;                 ///< nx · ny
  int measured_cells = 0;
  int filled_cells = 0;
  double coverage = 0.0;           ///< measured_cells / cells
  double largest_hole_size = 0.0;  ///< m, 2 × the largest node distance to a measured node
  Eigen::Vector2d largest_hole_center = Eigen::Vector2d::Zero();  ///< that node
};

struct GroundFit {
  ElevationGrid grid;
  Eigen::MatrixXi measured;  ///< ny × nx, 1 where the node height came from points
  GroundFitReport report;
};

/// Steps 1–5. ConfigError for bad parameters or a cloud with too few finite points (fewer than
/// 16 · min_points, or an area smaller than 3 spacings); NonFiniteError for NaN points;
/// DomainError when the cloud does not cover the area (a hole larger than max_hole_size, or no
/// measured cell at all).
GroundFit fitGround(const PointCloud& cloud, const GroundFitParams& params = {});

/// fitGround, then the C² spline (named `name`).
std::shared_ptr<const GridSurface> fitGroundSurface(const PointCloud& cloud,
                                                    const GroundFitParams& params = {},
                                                    GroundFitReport* report = nullptr,
                                                    const std::string& name = "ground");

}  // namespace ommpc::surfaces
