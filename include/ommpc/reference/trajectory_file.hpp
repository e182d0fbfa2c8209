#pragma once
/// \file
/// Trajectory files: CSV tables of flat outputs over time (schema in docs/trajectory-files.md).
///
/// Reading: the columns t, p.x, p.y, p.z are required; v, a, j, s (each as a complete .x/.y/.z
/// set), heading and heading_rate are optional.  Times are shifted so the first row is at
/// t = 0.  The trajectory is the minimum-snap Hermite spline through the rows (degree 7, or 9
/// when snap is given): it passes through every given value — positions and any given
/// derivatives — and the missing derivatives come from the spline, so p, v, a, j, s are
/// consistent with each other at every time.  At the two ends the missing derivatives are
/// estimated by a least-squares polynomial (degree ≤ 7) through the nearest 10 rows.
/// evaluate(t) finds the segment by binary search and holds the end values outside
/// [0, duration()].
///
/// Every problem is a ConfigError whose message begins "<file>:<line>: " (or "<file>: " when
/// no line applies); offending text is quoted truncated to 40 characters, non-printable bytes
/// escaped.  A UTF-8 byte order mark and LF, CRLF or CR line ends are accepted.
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "ommpc/models/quadrotor.hpp"
#include "ommpc/reference/csv_limits.hpp"
#include "ommpc/reference/trajectory.hpp"

namespace ommpc::reference {

struct TrajectoryFileOptions {
  /// Check the thrust reference ‖a − g‖ of every row against [thrustMin, thrustMax].
  bool checkThrust = true;
  /// Gravity, frame (ENU: g = (0, 0, −|g|), NED: (0, 0, +|g|)) and thrust limits.
  models::QuadrotorParams vehicle{};
  CsvLimits limits{};
};

/// Reads a trajectory file; name() is the file name without directories.
TrajectoryPtr readTrajectoryFile(const std::string& path,
                                 const TrajectoryFileOptions& options = {});
/// The same for the text of a file in memory; `name` stands for the file in messages.
TrajectoryPtr parseTrajectoryCsv(std::string_view text, const std::string& name,
                                 const TrajectoryFileOptions& options = {});

/// Which optional columns writeTrajectoryFile writes (t and p.x, p.y, p.z always).
struct TrajectoryFileColumns {
  bool velocity = true;
  bool acceleration = true;
  bool jerk = true;
  bool snap = true;
  bool heading = true;
  bool headingRate = true;
};

/// Writes the trajectory sampled at n + 1 uniform times 0, T/n, …, T with n = ceil(T/dt)
/// (rows at most dt apart, the last at t = T), numbers in the shortest form that reads back
/// exactly.  ConfigError for dt ≤ 0, a trajectory of zero duration, more than 10⁷ rows or a file
/// that cannot be written.
void writeTrajectoryFile(const std::string& path, const Trajectory& trajectory, double dt,
                         const TrajectoryFileColumns& columns = {});

/// A numeric CSV table as read by readNumericCsv: the header (lower-cased, trimmed names) and
/// the rows, each with its line number in the file.
struct CsvTable {
  std::string path;
  int headerLine = 0;
  std::vector<std::string> columns;
  std::vector<int> lines;      ///< line number of each row (1-based)
  std::vector<double> values;  ///< row-major, rows × columns

  int rowCount() const { return static_cast<int>(lines.size()); }
  int columnCount() const { return static_cast<int>(columns.size()); }
  double at(int row, int column) const { return values[row * columns.size() + column]; }
  /// "path:line" of a row; "path:headerLine" for row −1.
  std::string where(int row) const;
  /// The index of the one column named by any of the aliases (case-insensitive), −1 if none.
  /// ConfigError "path:headerLine: columns 'x' and 'p.x' both give p.x" when two are present.
  int find(std::initializer_list<std::string_view> aliases) const;
  /// ConfigError naming the first column not in `used` (an unknown column), with the list of
  /// known names.
  void rejectOthers(const std::vector<int>& used, const std::string& knownNames) const;
};

/// Reads a CSV file of numbers: the first line that is neither blank nor a comment (`#`) is the
/// header; every other such line has as many comma-separated fields as the header, each a
/// finite decimal number (surrounding spaces are ignored; a field may be enclosed in double
/// quotes, "t","p.x" as spreadsheets write them).  ConfigError "path:line: …" for a path that is
/// not a readable regular file (a directory, FIFO or device is refused before opening), a file
/// beyond the limits, an empty or duplicate column name, a wrong number of fields, a field that
/// is empty, not a number or not finite.
CsvTable readNumericCsv(const std::string& path, const CsvLimits& limits = {});
/// The same for text in memory; `name` stands for the file in messages.
CsvTable parseNumericCsv(std::string_view text, const std::string& name,
                         const CsvLimits& limits = {});

}  // namespace ommpc::reference
