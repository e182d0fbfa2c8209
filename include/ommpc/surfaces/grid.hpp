#pragma once
/// \file grid.hpp
/// Regular elevation grids and their C² interpolation.
///
/// An `ElevationGrid` holds heights on nodes (origin.x + i·dx, origin.y + j·dy), i < nx, j < ny,
/// stored as `heights(j, i)` (rows = y, columns = x). `GridSurface` interpolates it with the
/// tensor-product cubic *spline* (not-a-knot by default, or natural): F, ∇F and ∇²F are
/// continuous everywhere, the spline passes through every node, and with not-a-knot ends it
/// reproduces every polynomial of degree ≤ 3 in x and ≤ 3 in y exactly. The spline is built once
/// (node slopes by a tridiagonal solve per row and column, then one 4×4 power-basis patch per
/// cell), so `evaluate` is a cell look-up and a 4×4 polynomial: no heap allocation. Outside the
/// grid's rectangle `evaluate` throws DomainError.
///
/// Files (every error is a ConfigError naming the file and, for text, the line):
///  * CSV (`loadElevationCsv`): `# origin: x0, y0` and `# spacing: dx[, dy]` header lines, then
///    one row of comma-separated heights per y (first row y = y0), one column per x (first
///    column x = x0). Other lines starting with '#' and blank lines are ignored.
///  * PGM (`loadElevationPgm`): binary P5 or ASCII P2 greymaps, maxval up to 65535 (16-bit P5
///    samples are big-endian); height = offset + scale · count; origin and spacing come from the
///    caller. The image's top row is the largest y by default (a map seen from above).
///  PNG is not read (convert with `pngtopnm` or `convert in.png out.pgm`).
///  Both accept only regular files (a directory, FIFO or device is refused before opening) no
///  larger than GridLimits::maxBytes, with at most GridLimits::maxNodes nodes (checked before
///  the heights are stored); the CSV reader accepts a UTF-8 byte order mark and LF, CRLF or CR
///  line ends. Offending text is quoted truncated to 40 characters, non-printable bytes escaped.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/StdVector>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "ommpc/manifold/surface.hpp"

namespace ommpc::surfaces {

/// Heights on a regular grid: heights(j, i) is z at (origin.x + i·dx, origin.y + j·dy).
struct ElevationGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double dx = 1.0;
  double dy = 1.0;
  Eigen::MatrixXd heights;  ///< ny × nx

  int nx() const { return static_cast<int>(heights.cols()); }
  int ny() const { return static_cast<int>(heights.rows()); }
  /// The rectangle spanned by the nodes.
  Eigen::AlignedBox2d box() const;
  Eigen::Vector2d node(int i, int j) const { return origin + Eigen::Vector2d(i * dx, j * dy); }
  /// ConfigError unless the origin and spacings are finite, the spacings positive, there are
  /// at least 4 nodes per axis (a cubic spline needs 4) and every height is finite. `source`
  /// prefixes the message (e.g. a file name).
  void validate(const std::string& source = "elevation grid") const;
};

enum class SplineEnd {
  NotAKnot,  ///< third derivative continuous at the second and last-but-one node
  Natural,   ///< zero second derivative across the boundary
};

/// The C² tensor-product cubic spline through an elevation grid.
class GridSurface final : public SurfaceFunction {
 public:
  explicit GridSurface(ElevationGrid grid, SplineEnd end = SplineEnd::NotAKnot,
                       std::string name = "grid");

  /// F, ∇F, ∇²F; throws DomainError outside `domainBox()` and NonFiniteError for NaN input.
  SurfaceLocal evaluate(const Eigen::Vector2d& xy) const override;
  double height(const Eigen::Vector2d& xy) const override;
  Eigen::AlignedBox2d domainBox() const override { return box_; }
  std::string name() const override { return name_; }

  const ElevationGrid& grid() const { return grid_; }
  SplineEnd splineEnd() const { return end_; }

 private:
  /// The cell containing xy (clamped into the grid) and the local coordinates in [0, 1]².
  int locate(const Eigen::Vector2d& xy, double& u, double& v) const;

  ElevationGrid grid_;
  SplineEnd end_;
  std::string name_;
  Eigen::AlignedBox2d box_;
  /// Per cell (i, j) at index j·(nx−1) + i: C(a, b) multiplies u^a v^b, u, v ∈ [0, 1].
  std::vector<Eigen::Matrix4d, Eigen::aligned_allocator<Eigen::Matrix4d>> coeffs_;
};

/// Node slopes dz/dt of the 1-D cubic spline through each column of `values` (nodes along the
/// rows, spacing h). Exposed for tests and for other grids.
Eigen::MatrixXd splineSlopes(const Eigen::MatrixXd& values, double h, SplineEnd end);

/// Size limits of the grid readers, checked before anything is allocated so that a huge or
/// hostile file fails at once with a ConfigError naming the limit. A GridSurface takes about
/// 200 bytes per node (the 4 × 4 patch of each cell and the node slopes), so the default node
/// limit bounds it near 850 MB. Raise them (PgmOptions::limits, the `limits` argument) for
/// larger maps.
struct GridLimits {
  std::uintmax_t maxBytes = std::uintmax_t{512} << 20;  ///< file size: 512 MiB
  long long maxNodes = 4'194'304;                       ///< nx · ny: 2048 × 2048
};

/// Reads the CSV format above.
ElevationGrid loadElevationCsv(const std::string& path, const GridLimits& limits = {});
/// The same for the text of a file in memory; `name` stands for the file in messages.
ElevationGrid parseElevationCsv(std::string_view text, const std::string& name,
                                const GridLimits& limits = {});
/// Writes the CSV format above (17 significant digits, so a load reproduces the grid).
void saveElevationCsv(const std::string& path, const ElevationGrid& grid);

struct PgmOptions {
  double scale = 1.0;   ///< metres per count
  double offset = 0.0;  ///< height of count 0
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double dx = 1.0;
  double dy = 1.0;
  /// true: image row 0 is the largest y (north up); false: image row 0 is y = origin.y.
  bool top_row_is_max_y = true;
  GridLimits limits{};
  void validate() const;
};

/// Reads a P5 (binary) or P2 (ASCII) greymap with maxval 1…65535 (one image: bytes after the
/// raster of a P5 file, or samples beyond width × height in a P2 file, are an error).
ElevationGrid loadElevationPgm(const std::string& path, const PgmOptions& options);
/// The same for the bytes of a file in memory; `name` stands for the file in messages.
ElevationGrid parseElevationPgm(std::string_view data, const std::string& name,
                                const PgmOptions& options);

/// loadElevationCsv + GridSurface (the surface is named after the file).
std::shared_ptr<const GridSurface> loadGridSurfaceCsv(const std::string& path,
                                                      SplineEnd end = SplineEnd::NotAKnot,
                                                      const GridLimits& limits = {});
/// loadElevationPgm + GridSurface.
std::shared_ptr<const GridSurface> loadGridSurfacePgm(const std::string& path,
                                                      const PgmOptions& options,
                                                      SplineEnd end = SplineEnd::NotAKnot);

}  // namespace ommpc::surfaces
