#include "ommpc/reference/trajectory_file.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <new>
#include <numbers>
#include <string>
#include <system_error>
#include <utility>

#include "../util/input.hpp"
#include "../util/text.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/min_snap.hpp"
#include "ommpc/reference/spline.hpp"

namespace ommpc::reference {
namespace {
using detail::formatNumber;
using detail::lower;
using detail::trim;

constexpr double kPi = std::numbers::pi;

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(
        trim(line.substr(start, comma == std::string_view::npos ? line.npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

/// Quantities of a trajectory file: canonical name and aliases, in column-group order.
struct Quantity {
  const char* canonical;
  std::initializer_list<std::string_view> aliases;
};

// Position, then v, a, j, s: index 3·g + axis.
const Quantity kVectorColumns[5][3] = {
    {{"p.x", {"p.x", "px", "p_x", "x"}},
     {"p.y", {"p.y", "py", "p_y", "y"}},
     {"p.z", {"p.z", "pz", "p_z", "z"}}},
    {{"v.x", {"v.x", "vx", "v_x"}}, {"v.y", {"v.y", "vy", "v_y"}}, {"v.z", {"v.z", "vz", "v_z"}}},
    {{"a.x", {"a.x", "ax", "a_x"}}, {"a.y", {"a.y", "ay", "a_y"}}, {"a.z", {"a.z", "az", "a_z"}}},
    {{"j.x", {"j.x", "jx", "j_x"}}, {"j.y", {"j.y", "jy", "j_y"}}, {"j.z", {"j.z", "jz", "j_z"}}},
    {{"s.x", {"s.x", "sx", "s_x"}}, {"s.y", {"s.y", "sy", "s_y"}}, {"s.z", {"s.z", "sz", "s_z"}}},
};
const char* const kGroupNames[5] = {"position", "velocity", "acceleration", "jerk", "snap"};
constexpr const char* kKnownColumns =
    "t (time); p.x, p.y, p.z (px…, p_x…, x, y, z); v.x… (vx…, v_x…); a.x…; j.x…; s.x…; "
    "heading (yaw, psi); heading_rate (headingrate, yaw_rate, psi_dot)";

std::string aliasList(const Quantity& q) {
  std::string s;
  for (std::string_view a : q.aliases) {
    if (a == q.canonical) continue;
    s += (s.empty() ? "" : ", ") + std::string(a);
  }
  return s;
}

/// Derivatives 1..order of a channel at one end, from a least-squares polynomial of degree
/// ≤ 7 through the nearest ≤ 10 rows (times relative to that end, scaled to O(1)).
Eigen::VectorXd endDerivatives(const std::vector<double>& t, const Eigen::VectorXd& y, bool atEnd,
                               int order) {
  const int K = static_cast<int>(t.size());
  const int n = std::min(K, 10);
  const int deg = std::min(n - 1, 7);
  const int first = atEnd ? K - n : 0;
  const double t0 = atEnd ? t[K - 1] : t[0];
  const double span = std::abs(t[first + n - 1] - t[first]);
  Eigen::MatrixXd V(n, deg + 1);
  Eigen::VectorXd rhs(n);
  for (int i = 0; i < n; ++i) {
    const double x = (t[first + i] - t0) / span;
    double xp = 1.0;
    for (int k = 0; k <= deg; ++k) {
      V(i, k) = xp;
      xp *= x;
    }
    rhs(i) = y(first + i);
  }
  const Eigen::VectorXd c = V.colPivHouseholderQr().solve(rhs);
  Eigen::VectorXd d = Eigen::VectorXd::Zero(order + 1);
  double fact = 1.0, scale = 1.0;
  for (int r = 1; r <= order; ++r) {
    fact *= r;
    scale *= span;
    d(r) = r <= deg ? c(r) * fact / scale : 0.0;
  }
  return d;
}

void appendNumber(std::string& line, double x) {
  char buf[40];
  const std::to_chars_result res = std::to_chars(buf, buf + sizeof buf, x);
  line.append(buf, res.ptr);
}

}  // namespace

std::string CsvTable::where(int row) const {
  return path + ":" + std::to_string(row < 0 ? headerLine : lines[row]);
}

int CsvTable::find(std::initializer_list<std::string_view> aliases) const {
  int found = -1;
  for (int c = 0; c < columnCount(); ++c) {
    for (std::string_view a : aliases) {
      if (columns[c] != a) continue;
      if (found >= 0) {
        throw ConfigError(where(-1) + ": duplicate column: '" + columns[found] + "' and '" +
                          columns[c] + "' both give " + std::string(*aliases.begin()));
      }
      found = c;
    }
  }
  return found;
}

void CsvTable::rejectOthers(const std::vector<int>& used, const std::string& knownNames) const {
  for (int c = 0; c < columnCount(); ++c) {
    if (std::find(used.begin(), used.end(), c) == used.end()) {
      throw ConfigError(where(-1) + ": unknown column " + detail::quote(columns[c]) + " (known: " +
                        knownNames + "; the first line that is not a comment must be the header)");
    }
  }
}

namespace {

/// A field without its enclosing double quotes ("t" → t); ConfigError for a quote elsewhere.
std::string_view unquote(std::string_view f, const std::function<std::string()>& where) {
  if (f.size() >= 2 && f.front() == '"' && f.back() == '"') {
    f = trim(f.substr(1, f.size() - 2));
  }
  if (f.find('"') != std::string_view::npos) {
    throw ConfigError(where() + ": field " + detail::quote(f) +
                      " has a stray double quote (quote whole fields, \"like this\", or none)");
  }
  return f;
}

}  // namespace

static std::function<std::string(const std::string&)> cannotOpen(const std::string& path) {
  return [path](const std::string& why) { return path + ": cannot open file (" + why + ")"; };
}

CsvTable readNumericCsv(const std::string& path, const CsvLimits& limits) {
  try {
    const std::string text =
        detail::readInputFile(path, path, limits.maxBytes, "CsvLimits::maxBytes", cannotOpen(path));
    return parseNumericCsv(text, path, limits);
  } catch (const std::bad_alloc&) {
    throw ConfigError(path + ": out of memory while reading the file (see CsvLimits)");
  }
}

CsvTable parseNumericCsv(std::string_view text, const std::string& path, const CsvLimits& limits) {
  CsvTable table;
  table.path = path;
  if (text.size() > limits.maxBytes) {
    throw ConfigError(path + ": " + std::to_string(text.size()) +
                      " bytes, more than the limit of " + std::to_string(limits.maxBytes) +
                      " (CsvLimits::maxBytes)");
  }
  detail::LineSplitter lines(text);
  std::string_view raw;
  bool haveHeader = false;
  while (lines.next(raw)) {
    const int lineNo = lines.lineNumber();
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    auto where = [&] { return path + ":" + std::to_string(lineNo); };
    const std::vector<std::string_view> fields = split(line);
    if (!haveHeader) {
      haveHeader = true;
      table.headerLine = lineNo;
      if (fields.size() > static_cast<std::size_t>(limits.maxColumns)) {
        throw ConfigError(where() + ": header: " + std::to_string(fields.size()) +
                          " columns, more than the limit of " + std::to_string(limits.maxColumns) +
                          " (CsvLimits::maxColumns)");
      }
      for (std::size_t c = 0; c < fields.size(); ++c) {
        std::string name = lower(unquote(fields[c], where));
        if (name.empty()) {
          throw ConfigError(where() + ": header: column " + std::to_string(c + 1) + " has no name");
        }
        if (std::find(table.columns.begin(), table.columns.end(), name) != table.columns.end()) {
          throw ConfigError(where() + ": header: duplicate column " + detail::quote(name));
        }
        table.columns.push_back(std::move(name));
      }
      continue;
    }
    if (fields.size() != table.columns.size()) {
      throw ConfigError(where() + ": " + std::to_string(fields.size()) + " field(s), expected " +
                        std::to_string(table.columns.size()) + " (as the header on line " +
                        std::to_string(table.headerLine) + ")");
    }
    if (table.rowCount() >= limits.maxRows) {
      throw ConfigError(where() + ": more than " + std::to_string(limits.maxRows) +
                        " data rows (the limit CsvLimits::maxRows)");
    }
    for (std::size_t c = 0; c < fields.size(); ++c) {
      auto col = [&] { return "column '" + table.columns[c] + "'"; };
      std::string_view f = unquote(fields[c], where);
      if (f.empty()) throw ConfigError(where() + ": " + col() + " is empty");
      const std::string shown = detail::quote(f);
      if (f.front() == '+') f.remove_prefix(1);
      double v = 0.0;
      const std::from_chars_result res = std::from_chars(f.data(), f.data() + f.size(), v);
      if (res.ec == std::errc::result_out_of_range) {
        throw ConfigError(where() + ": " + col() + ": " + shown +
                          " is out of the range of a double");
      }
      if (res.ec != std::errc() || res.ptr != f.data() + f.size()) {
        throw ConfigError(where() + ": " + col() + ": " + shown + " is not a number");
      }
      if (!std::isfinite(v))
        throw ConfigError(where() + ": " + col() + ": " + shown + " is not finite");
      table.values.push_back(v);
    }
    table.lines.push_back(lineNo);
  }
  if (!haveHeader) throw ConfigError(path + ": no header line (the file is empty)");
  return table;
}

namespace {

/// Why the spline through a table's rows failed, in terms of the file: the shortest time step
/// and the largest value, where they are.
std::string explainSplineFailure(const CsvTable& table, int timeColumn) {
  int shortest = 1;
  for (int r = 2; r < table.rowCount(); ++r) {
    const double d = table.at(r, timeColumn) - table.at(r - 1, timeColumn);
    if (d < table.at(shortest, timeColumn) - table.at(shortest - 1, timeColumn)) shortest = r;
  }
  int bigRow = 0, bigCol = 0;
  for (int r = 0; r < table.rowCount(); ++r) {
    for (int c = 0; c < table.columnCount(); ++c) {
      if (c == timeColumn) continue;
      if (std::abs(table.at(r, c)) > std::abs(table.at(bigRow, bigCol)) || bigCol == timeColumn) {
        bigRow = r;
        bigCol = c;
      }
    }
  }
  const double step = table.at(shortest, timeColumn) - table.at(shortest - 1, timeColumn);
  return table.path +
         ": the rows cannot be joined by a finite spline (the derivatives overflow): " +
         "the shortest time step is " + formatNumber(step) + " s (lines " +
         std::to_string(table.lines[shortest - 1]) + "-" + std::to_string(table.lines[shortest]) +
         "), the largest value " + formatNumber(table.at(bigRow, bigCol)) + " (line " +
         std::to_string(table.lines[bigRow]) + ", column '" + table.columns[bigCol] +
         "'); space the rows further apart in time or check the units of the values";
}

TrajectoryPtr trajectoryFromTable(const CsvTable& table, const TrajectoryFileOptions& options);

}  // namespace

TrajectoryPtr readTrajectoryFile(const std::string& path, const TrajectoryFileOptions& options) {
  if (options.checkThrust) options.vehicle.validate();
  const CsvTable table = readNumericCsv(path, options.limits);
  try {
    return trajectoryFromTable(table, options);
  } catch (const std::bad_alloc&) {
    throw ConfigError(path + ": out of memory building the trajectory (see CsvLimits)");
  }
}

TrajectoryPtr parseTrajectoryCsv(std::string_view text, const std::string& name,
                                 const TrajectoryFileOptions& options) {
  if (options.checkThrust) options.vehicle.validate();
  const CsvTable table = parseNumericCsv(text, name, options.limits);
  return trajectoryFromTable(table, options);
}

namespace {

TrajectoryPtr trajectoryFromTable(const CsvTable& table, const TrajectoryFileOptions& options) {
  const std::string& path = table.path;
  const std::string header = table.where(-1);
  std::vector<int> used;

  const int ct = table.find({"t", "time"});
  if (ct < 0) throw ConfigError(header + ": missing required column 't' (time, s)");
  used.push_back(ct);
  int col[5][3];
  bool have[5] = {false, false, false, false, false};
  for (int g = 0; g < 5; ++g) {
    int count = 0;
    std::string missing;
    for (int a = 0; a < 3; ++a) {
      col[g][a] = table.find(kVectorColumns[g][a].aliases);
      if (col[g][a] >= 0) {
        ++count;
        used.push_back(col[g][a]);
      } else {
        missing +=
            (missing.empty() ? "'" : ", '") + std::string(kVectorColumns[g][a].canonical) + "'";
      }
    }
    if (g == 0 && count < 3) {
      throw ConfigError(header + ": missing required column(s) " + missing + " (aliases: " +
                        aliasList(kVectorColumns[0][0]) + " and likewise for y, z)");
    }
    if (count > 0 && count < 3) {
      throw ConfigError(header + ": " + kGroupNames[g] +
                        " columns must come as a complete set of three; missing " + missing);
    }
    have[g] = count == 3;
  }
  const int chd = table.find({"heading", "yaw", "psi"});
  const int chr = table.find({"heading_rate", "headingrate", "yaw_rate", "psi_dot"});
  if (chd >= 0) used.push_back(chd);
  if (chr >= 0) used.push_back(chr);
  if (chr >= 0 && chd < 0) {
    throw ConfigError(header + ": column '" + table.columns[chr] +
                      "' needs a heading column (heading, yaw or psi)");
  }
  table.rejectOthers(used, kKnownColumns);

  const int K = table.rowCount();
  if (K < 2) {
    throw ConfigError(path + ": " + std::to_string(K) + " data row(s); at least 2 are needed");
  }
  for (int r = 1; r < K; ++r) {
    const double t = table.at(r, ct), tp = table.at(r - 1, ct);
    if (!(t > tp)) {
      throw ConfigError(table.where(r) + ": time " + formatNumber(t) +
                        " is not after the previous row's " + formatNumber(tp) +
                        " (times must increase strictly)");
    }
  }

  const int order = have[4] ? 4 : 3;
  const double t0 = table.at(0, ct);
  std::vector<double> t(K);
  for (int r = 0; r < K; ++r) t[r] = table.at(r, ct) - t0;
  if (!std::isfinite(t[K - 1])) {
    throw ConfigError(table.where(K - 1) + ": the times span from " + formatNumber(t0) + " to " +
                      formatNumber(table.at(K - 1, ct)) + " s, too long to be represented");
  }
  for (int r = 1; r < K; ++r) {
    if (!(t[r] > t[r - 1])) {
      throw ConfigError(table.where(r) + ": time " + formatNumber(table.at(r, ct)) +
                        " is too close to the previous row's to be resolved");
    }
  }
  std::vector<SplineKnot> knots(K);
  for (int r = 0; r < K; ++r) {
    SplineKnot& kn = knots[r];
    kn.t = t[r];
    for (int g = 0; g <= order; ++g) {
      if (!have[g]) continue;
      for (int a = 0; a < 3; ++a) {
        kn.value(g, a) = table.at(r, col[g][a]);
        kn.fixed(g, a) = true;
      }
    }
  }
  // Heading: unwrapped (each step taken the short way round), rate where given.
  if (chd >= 0) {
    double previous = 0.0;
    for (int r = 0; r < K; ++r) {
      const double raw = table.at(r, chd);
      const double psi = r == 0 ? raw : previous + std::remainder(raw - previous, 2.0 * kPi);
      knots[r].value(0, 3) = psi;
      knots[r].fixed(0, 3) = true;
      if (chr >= 0) {
        knots[r].value(1, 3) = table.at(r, chr);
        knots[r].fixed(1, 3) = true;
      }
      previous = psi;
    }
  } else {
    for (SplineKnot& kn : knots) kn.fixed.col(3).setConstant(true);  // zero heading
  }
  // End conditions: the missing derivatives at the first and last row from a local fit.
  const int channels = chd >= 0 ? 4 : 3;
  for (int ch = 0; ch < channels; ++ch) {
    Eigen::VectorXd y(K);
    for (int r = 0; r < K; ++r) y(r) = knots[r].value(0, ch);
    for (int end = 0; end < 2; ++end) {
      SplineKnot& kn = knots[end == 0 ? 0 : K - 1];
      const Eigen::VectorXd d = endDerivatives(t, y, end == 1, order);
      for (int r = 1; r <= order; ++r) {
        if (kn.fixed(r, ch)) continue;
        kn.value(r, ch) = d(r);
        kn.fixed(r, ch) = true;
      }
    }
  }
  PiecewisePolynomial P;
  bool finite = true;
  for (const SplineKnot& kn : knots) finite = finite && kn.value.allFinite();
  if (!finite) throw ConfigError(explainSplineFailure(table, ct));
  try {
    P = solveMinSnapSpline(knots, order);
  } catch (const ConfigError&) {
    throw ConfigError(explainSplineFailure(table, ct));
  }

  if (options.checkThrust) {
    const models::QuadrotorParams& q = options.vehicle;
    const Eigen::Vector3d g(0.0, 0.0,
                            q.frame == models::FrameConvention::EnuFlu ? -q.gravity : q.gravity);
    // At every row and halfway between rows (reported as "file:17-18").
    auto check = [&](int r, bool between) {
      const double time = between ? 0.5 * (t[r] + t[r + 1]) : t[r];
      const Eigen::Vector3d a = P.evaluate(time).block<1, 3>(2, 0).transpose();
      const double thrust = (a - g).norm();
      if (!std::isfinite(thrust)) throw ConfigError(explainSplineFailure(table, ct));
      if (thrust >= q.thrustMin && thrust <= q.thrustMax) return;
      const std::string where = between
                                    ? path + ":" + std::to_string(table.lines[r]) + "-" +
                                          std::to_string(table.lines[r + 1]) + " (between the rows)"
                                    : table.where(r);
      throw ConfigError(where + ": thrust reference |a - g| = " + formatNumber(thrust) +
                        " m/s^2 is outside the vehicle's range [" + formatNumber(q.thrustMin) +
                        ", " + formatNumber(q.thrustMax) + "] (a = (" + formatNumber(a.x()) + ", " +
                        formatNumber(a.y()) + ", " + formatNumber(a.z()) + ") m/s^2)");
    };
    for (int r = 0; r < K; ++r) {
      check(r, false);
      if (r + 1 < K) check(r, true);
    }
  }
  return std::make_shared<const PolynomialTrajectory>(
      std::filesystem::path(path).filename().string(), std::move(P));
}

}  // namespace

void writeTrajectoryFile(const std::string& path, const Trajectory& trajectory, double dt,
                         const TrajectoryFileColumns& columns) {
  const double T = trajectory.duration();
  if (!(std::isfinite(dt) && dt > 0.0)) {
    throw ConfigError(path + ": sample period dt must be positive and finite, got " +
                      formatNumber(dt));
  }
  if (!(std::isfinite(T) && T > 0.0)) {
    throw ConfigError(path + ": trajectory '" + trajectory.name() + "' has duration " +
                      formatNumber(T) + "; a file needs a positive duration");
  }
  const double rows = std::ceil(T / dt);
  if (!(rows <= 1e7)) {
    throw ConfigError(path + ": " + formatNumber(rows + 1) + " rows (duration " + formatNumber(T) +
                      " s, dt " + formatNumber(dt) + " s) exceed the limit of 10^7");
  }
  const int n = std::max(1, static_cast<int>(rows));
  std::ofstream out(path);
  if (!out) throw ConfigError(path + ": cannot open for writing (" + std::strerror(errno) + ")");
  std::string line = "t,p.x,p.y,p.z";
  const bool groups[4] = {columns.velocity, columns.acceleration, columns.jerk, columns.snap};
  for (int g = 0; g < 4; ++g) {
    if (!groups[g]) continue;
    for (int a = 0; a < 3; ++a) line += std::string(",") + kVectorColumns[g + 1][a].canonical;
  }
  if (columns.heading) line += ",heading";
  if (columns.headingRate) line += ",heading_rate";
  out << line << '\n';
  for (int k = 0; k <= n; ++k) {
    const double t = k == n ? T : T * k / n;
    const FlatOutput f = trajectory.evaluate(t);
    const Eigen::Vector3d* vec[5] = {&f.p, &f.v, &f.a, &f.j, &f.s};
    line.clear();
    appendNumber(line, t);
    for (int g = 0; g < 5; ++g) {
      if (g > 0 && !groups[g - 1]) continue;
      if (!vec[g]->allFinite()) {
        throw ConfigError(path + ": trajectory '" + trajectory.name() + "' has a non-finite " +
                          kGroupNames[g] + " at t = " + formatNumber(t));
      }
      for (int a = 0; a < 3; ++a) {
        line += ',';
        appendNumber(line, (*vec[g])(a));
      }
    }
    if (columns.heading) {
      line += ',';
      appendNumber(line, f.heading);
    }
    if (columns.headingRate) {
      line += ',';
      appendNumber(line, f.headingRate);
    }
    if ((columns.heading && !std::isfinite(f.heading)) ||
        (columns.headingRate && !std::isfinite(f.headingRate))) {
      throw ConfigError(path + ": trajectory '" + trajectory.name() +
                        "' has a non-finite heading at t = " + formatNumber(t));
    }
    out << line << '\n';
  }
  out.flush();
  if (!out) throw ConfigError(path + ": write error");
}

// ---- waypoint files (min-snap) -------------------------------------------------------------

namespace {

std::vector<Waypoint> waypointsFromTable(const CsvTable& table) {
  const int cx = table.find({"x", "p.x", "px", "p_x"});
  const int cy = table.find({"y", "p.y", "py", "p_y"});
  const int cz = table.find({"z", "p.z", "pz", "p_z"});
  const int ch = table.find({"heading", "yaw", "psi"});
  const int ct = table.find({"t", "time"});
  const char* names[3] = {"x", "y", "z"};
  const int cp[3] = {cx, cy, cz};
  for (int i = 0; i < 3; ++i) {
    if (cp[i] < 0) {
      throw ConfigError(table.where(-1) + ": missing required column '" + names[i] +
                        "' (a waypoint file has columns x,y,z and optionally heading, t)");
    }
  }
  std::vector<int> used = {cx, cy, cz};
  if (ch >= 0) used.push_back(ch);
  if (ct >= 0) used.push_back(ct);
  table.rejectOthers(used, "x, y, z (or p.x, px, p_x, …), heading (yaw, psi), t (time)");
  if (table.rowCount() < 2) {
    throw ConfigError(table.path + ": " + std::to_string(table.rowCount()) +
                      " waypoint(s); at least 2 are needed");
  }
  std::vector<Waypoint> w(table.rowCount());
  for (int r = 0; r < table.rowCount(); ++r) {
    w[r].p = Eigen::Vector3d(table.at(r, cx), table.at(r, cy), table.at(r, cz));
    if (ch >= 0) w[r].heading = table.at(r, ch);
    if (ct >= 0) w[r].t = table.at(r, ct);
    if (r == 0) continue;
    if (ct >= 0 && !(*w[r].t > *w[r - 1].t)) {
      throw ConfigError(table.where(r) + ": time " + formatNumber(*w[r].t) +
                        " is not after the previous row's " + formatNumber(*w[r - 1].t) +
                        (*w[r].t == *w[r - 1].t ? " (two waypoints at the same time)" : "") +
                        "; times must increase strictly");
    }
    if (ct < 0 && (w[r].p - w[r - 1].p).norm() < 1e-9) {
      throw ConfigError(table.where(r) +
                        ": waypoint coincides with the previous one (add a column t to hover)");
    }
  }
  if (ct >= 0 && !std::isfinite(*w.back().t - *w.front().t)) {
    throw ConfigError(table.where(table.rowCount() - 1) + ": the times span from " +
                      formatNumber(*w.front().t) + " to " + formatNumber(*w.back().t) +
                      " s, too long to be represented");
  }
  return w;
}

TrajectoryPtr minSnapFromTable(const CsvTable& table, const MinSnapParams& params) {
  MinSnapParams p = params;
  p.waypoints.clear();
  p.validate();  // the settings other than the waypoints (not the file's business)
  p.waypoints = waypointsFromTable(table);
  const bool timed = p.waypoints.front().t.has_value();
  if (timed && p.duration > 0.0) {
    throw ConfigError(table.path +
                      ": the file gives a time for every waypoint (column t), so a "
                      "total duration cannot also be imposed");
  }
  if (p.headingMode == HeadingMode::Waypoints && !p.waypoints.front().heading) {
    throw ConfigError(table.where(-1) + ": heading mode 'waypoints' needs a column heading");
  }
  try {
    return makeMinSnap(p);
  } catch (const ConfigError&) {
    // Overflow or an undetermined spline: say which rows are extreme.
    const std::vector<Waypoint>& w = p.waypoints;
    std::size_t closest = 1, far = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (w[i].p.cwiseAbs().maxCoeff() > w[far].p.cwiseAbs().maxCoeff()) far = i;
      if (i > 0 && (w[i].p - w[i - 1].p).norm() < (w[closest].p - w[closest - 1].p).norm()) {
        closest = i;
      }
    }
    std::string msg =
        table.path +
        ": no finite minimum-snap trajectory passes through these waypoints: the "
        "largest coordinate is " +
        formatNumber(w[far].p.cwiseAbs().maxCoeff()) + " m (line " +
        std::to_string(table.lines[far]) + "), the closest consecutive waypoints are " +
        formatNumber((w[closest].p - w[closest - 1].p).norm()) + " m apart (lines " +
        std::to_string(table.lines[closest - 1]) + "-" + std::to_string(table.lines[closest]) + ")";
    if (timed) {
      std::size_t shortest = 1;
      for (std::size_t i = 2; i < w.size(); ++i) {
        if (*w[i].t - *w[i - 1].t < *w[shortest].t - *w[shortest - 1].t) shortest = i;
      }
      msg += ", the shortest time step is " + formatNumber(*w[shortest].t - *w[shortest - 1].t) +
             " s (lines " + std::to_string(table.lines[shortest - 1]) + "-" +
             std::to_string(table.lines[shortest]) + ")";
    }
    throw ConfigError(msg + "; check the units, or space the waypoints further apart" +
                      (timed ? " in time" : ""));
  }
}

}  // namespace

std::vector<Waypoint> readWaypointFile(const std::string& path, const CsvLimits& limits) {
  return waypointsFromTable(readNumericCsv(path, limits));
}

std::vector<Waypoint> parseWaypointCsv(std::string_view text, const std::string& name,
                                       const CsvLimits& limits) {
  return waypointsFromTable(parseNumericCsv(text, name, limits));
}

TrajectoryPtr readMinSnapFile(const std::string& path, const MinSnapParams& params,
                              const CsvLimits& limits) {
  const CsvTable table = readNumericCsv(path, limits);
  try {
    return minSnapFromTable(table, params);
  } catch (const std::bad_alloc&) {
    throw ConfigError(path + ": out of memory building the trajectory (see CsvLimits)");
  }
}

TrajectoryPtr parseMinSnapCsv(std::string_view text, const std::string& name,
                              const MinSnapParams& params, const CsvLimits& limits) {
  return minSnapFromTable(parseNumericCsv(text, name, limits), params);
}

}  // namespace ommpc::reference
