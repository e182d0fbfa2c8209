#pragma once
/// \file path2d.hpp
/// Smooth planar paths in the X–Y plane for the ground vehicle, parametrized by arc length.
///
/// A Path2d interpolates waypoints p_0 … p_{N−1} with the natural quintic spline (open path)
/// or the periodic quintic spline (closed path) in the chord-length parameter u: one quintic per
/// segment, C⁴ at every waypoint (so the curvature κ, its derivative dκ/ds and d²κ/ds² are
/// continuous); the open spline has p''' = p'''' = 0 at both ends (it minimises ∫‖p'''‖² du).
/// The spline is then reparametrized by the horizontal arc length s ∈ [0, length()]: a table of
/// s at `samplesPerSegment` uniform parameter values per segment (5-point Gauss–Legendre on each
/// sub-interval), and at evaluation a binary search in it followed by Newton's method on
/// s(u) − s = 0 (quadrature from the table node), converged to ≈ 1e-13 m. So |dp/ds| = 1 to
/// rounding. Evaluation makes no heap allocation and does not throw.
///
/// Outside [0, length()] an open path is clamped (the end point, tangent and curvature are held);
/// a closed path is periodic, s is taken modulo length(), and heading(s) continues to unwind:
/// heading(s + L) = heading(s) + totalTurning() (2π k for a loop with winding number k, 0 for
/// a figure eight).
///
/// Conventions: heading ψ = atan2(t_y, t_x) of the unit tangent t, continuous (unwrapped) in s;
/// curvature κ = dψ/ds, signed (> 0 turning left, i.e. counter-clockwise); normal n = (−t_y, t_x).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "ommpc/reference/csv_limits.hpp"

namespace ommpc::reference {

/// A point of a path at arc length s.
struct PathPoint {
  double s = 0.0;                                      ///< arc length (clamped / wrapped), m
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< m
  Eigen::Vector2d tangent = Eigen::Vector2d::UnitX();  ///< unit, dp/ds
  double heading = 0.0;                                ///< atan2(t_y, t_x), unwrapped, rad
  double curvature = 0.0;                              ///< κ = dψ/ds, 1/m (signed)
  double curvatureRate = 0.0;                          ///< dκ/ds, 1/m²
};

class Path2d {
 public:
  /// Bound on the arc-length table (segments × nodes per segment, ~24 bytes a node): a path
  /// whose turns would need more is a ConfigError (checked before the table grows).
  static constexpr long long kMaxTableNodes = 1LL << 22;
  struct Options {
    /// Arc-length table nodes per spline segment (doubled automatically, up to 4096, while the
    /// tangent turns by more than 0.25 rad between nodes).
    int samplesPerSegment = 16;
    /// For messages only: the line of each waypoint in the file it came from (readPathFile
    /// sets it). Empty, or not one per waypoint: waypoints are named by index from 0.
    std::vector<int> sourceLines;
    void validate() const;  ///< ConfigError
  };

  /// The spline through the waypoints. Open: ≥ 2 waypoints (with two, their midpoint is added
  /// and the path is the straight segment); closed: ≥ 3 (the last connects back to the first,
  /// which must not be repeated at the end). Throws ConfigError naming the
  /// waypoint (its line with Options::sourceLines, else its index from 0) for a non-finite
  /// coordinate, two consecutive equal waypoints (also last = first when closed), too few
  /// waypoints, or a spline with a cusp (zero speed).
  Path2d(std::vector<Eigen::Vector2d> waypoints, bool closed, std::string name,
         const Options& options);
  /// With the default Options.
  Path2d(std::vector<Eigen::Vector2d> waypoints, bool closed, std::string name = "path");

  const std::string& name() const { return name_; }
  bool closed() const { return closed_; }
  /// Horizontal arc length of the whole path (one lap when closed), m.
  double length() const { return length_; }
  const std::vector<Eigen::Vector2d>& waypoints() const { return waypoints_; }
  /// Arc length at each waypoint (s_0 = 0, increasing); for a closed path one more entry, the
  /// length, for the return to the first waypoint.
  const std::vector<double>& waypointArcLengths() const { return knotS_; }
  int segmentCount() const { return static_cast<int>(segments_.size()); }
  /// heading(s + length()) − heading(s) for a closed path (a multiple of 2π); the heading change
  /// from start to end for an open path.
  double totalTurning() const { return turning_; }
  /// The box of the table nodes and waypoints, grown by the largest sag between nodes.
  Eigen::AlignedBox2d boundingBox() const { return box_; }

  /// Everything at arc length s (one Newton solve). No allocation.
  PathPoint evaluate(double s) const;
  Eigen::Vector2d position(double s) const { return evaluate(s).position; }
  Eigen::Vector2d tangent(double s) const { return evaluate(s).tangent; }
  double heading(double s) const { return evaluate(s).heading; }
  double curvature(double s) const { return evaluate(s).curvature; }
  double curvatureRate(double s) const { return evaluate(s).curvatureRate; }

  /// s wrapped into [0, length()) (closed) or clamped to [0, length()] (open).
  double normalize(double s) const;
  /// The spline parameter u (chord length from the first waypoint, m) at arc length s, and the
  /// segment containing it.
  double parameterAt(double s, int* segment = nullptr) const;
  /// Rows 0..5: the position and its derivatives of orders 1..5 with respect to the chord
  /// parameter u, of segment i at local parameter τ = u − u_i ∈ [0, h_i] (not clamped; τ = 0 and
  /// τ = h_i give the one-sided limits at the segment's waypoints). Columns: x, y.
  Eigen::Matrix<double, 6, 2> segmentDerivatives(int segment, double tau) const;
  /// Chord-parameter length h_i of segment i.
  double segmentParameterLength(int segment) const { return segments_[segment].h; }

 private:
  struct Segment {
    double h = 1.0;                                                       // chord parameter length
    double u0 = 0.0;                                                      // parameter at its start
    Eigen::Matrix<double, 6, 2> c = Eigen::Matrix<double, 6, 2>::Zero();  // Σ c_k x^k, x = τ/h
  };
  struct Node {
    double s = 0.0;    // arc length
    double psi = 0.0;  // unwrapped heading
    double du = 1.0;   // |dp/du| (continuous across segments)
  };
  void solveSpline();
  void buildTable(int perSegment);
  // dc/dx etc. of segment i at normalized x (derivatives w.r.t. x).
  void derivativesX(int segment, double x, Eigen::Vector2d& d1, Eigen::Vector2d* d2,
                    Eigen::Vector2d* d3) const;
  double speedX(int segment, double x) const;            // |dc/dx|
  double arcX(int segment, double x0, double x1) const;  // ∫ |dc/dx| dx, Gauss–Legendre
  PathPoint pointAt(int segment, double x, double s, double psiNear) const;
  // "line L" (Options::sourceLines) or "waypoint i" for waypoint i of waypoints_ (which has a
  // midpoint inserted for a two-point open path).
  std::string waypointLabel(int i) const;
  // "between <a> and <b>": the two waypoints of segment i.
  std::string segmentLabel(int i) const;
  // Normalized parameter x of arc length sn ∈ [0, L] (Newton), its table node and segment.
  double locate(double sn, std::size_t& node, int& segment) const;

  std::string name_;
  bool closed_ = false;
  bool midpointAdded_ = false;  // a two-point open path: waypoints_[1] is their midpoint
  Options opt_;
  std::vector<Eigen::Vector2d> waypoints_;
  std::vector<Segment> segments_;
  std::vector<double> knotS_;
  int perSegment_ = 16;
  std::vector<Node> table_;  // segments × perSegment_ + 1 nodes
  double length_ = 0.0;
  double turning_ = 0.0;
  Eigen::AlignedBox2d box_;
};

using Path2dPtr = std::shared_ptr<const Path2d>;

/// {"figure-eight", "s-curve", "road-loop"} (waypoints about 1.5 m apart, or 64 for the loop):
///  * figure-eight — closed: two 270° turns of radius 5.5 m joined by straights crossing at the
///    origin at ±45°, curvature ramped over 3 m (≈ 74 m, within ±13.4 m × ±5.5 m);
///  * s-curve — open: straight, 180° left turn, straight, 180° right turn, straight; radius
///    4.5 m, curvature ramps of 3 m (≈ 56 m, within ±9 m × ±9.1 m);
///  * road-loop — closed, counter-clockwise, r(θ) = 26 + 4 cos 3θ + 2.5 sin(2θ + 0.3) around the
///    origin (≈ 173 m, within ±31 m: fits the `road` surface's 80 m × 80 m domain).
std::vector<std::string> pathNames();
/// A built-in path by name, else a path file (readPathFile) when `nameOrFile` is a regular file.
/// ConfigError otherwise, listing the built-in names.
Path2dPtr makePath(const std::string& nameOrFile);

/// Reads a path file (docs/ugv-reference.md): CSV with columns x, y (aliases p.x/px/p_x,
/// p.y/py/p_y), one waypoint a row, comments `#`; a comment line `# closed: true` (or false;
/// also yes/no/1/0) makes the path closed (default open). Every problem is a ConfigError
/// beginning "<file>:<line>: " (or "<file>: "). name() is the file name without directories.
/// A waypoint where the chords to its neighbours turn by more than 150° (a reversal, a cusp
/// that a ground vehicle cannot drive forwards) is rejected with its line; so are coordinates
/// beyond 1e15 m and files beyond `limits`.
Path2dPtr readPathFile(const std::string& file, const Path2d::Options& options = {},
                       const CsvLimits& limits = {});
/// The same for the text of a file in memory; `name` stands for the file in messages.
Path2dPtr parsePathCsv(std::string_view text, const std::string& name,
                       const Path2d::Options& options = {}, const CsvLimits& limits = {});

}  // namespace ommpc::reference
