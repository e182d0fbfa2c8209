// Built-in planar paths and path files (see path2d.hpp).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "../util/input.hpp"
#include "../util/text.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/path2d.hpp"
#include "ommpc/reference/trajectory_file.hpp"

namespace ommpc::reference {
namespace {
using detail::lower;
using detail::trim;

constexpr double kPi = std::numbers::pi;

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// A piece of a curvature profile: `length` metres over which κ goes from k0 to k1 along the C¹
// smooth step 3x² − 2x³ (constant when k0 = k1).
struct Piece {
  double length, k0, k1;
};

// A turn by `angle` (signed) with curvature ramps of `ramp` metres up to 1/radius.
void addTurn(std::vector<Piece>& p, double angle, double radius, double ramp) {
  const double k = std::copysign(1.0 / radius, angle);
  const double hold = std::abs(angle) * radius - ramp;  // ∫κ = k (hold + ramp) = angle
  p.push_back({ramp, 0.0, k});
  p.push_back({hold, k, k});
  p.push_back({ramp, k, 0.0});
}

double profileCurvature(const std::vector<Piece>& pieces, double s) {
  for (const Piece& p : pieces) {
    if (s <= p.length) {
      const double x = s / p.length;
      return p.k0 + (p.k1 - p.k0) * x * x * (3.0 - 2.0 * x);
    }
    s -= p.length;
  }
  return pieces.back().k1;
}

// The curve from the origin with heading psi0 and this curvature profile, integrated by RK4 (steps
// ≤ 5 mm), sampled at n + 1 uniform arc lengths about `spacing` apart (n for a closed curve, whose
// end returns to the start).
std::vector<Eigen::Vector2d> integrateProfile(const std::vector<Piece>& pieces, double psi0,
                                              double spacing, bool closed,
                                              Eigen::Vector2d* end = nullptr) {
  double total = 0.0;
  for (const Piece& p : pieces) total += p.length;
  const int n = std::max(2, static_cast<int>(std::round(total / spacing)));
  const int m = static_cast<int>(std::ceil(total / n / 0.005));
  const double ds = total / (double(n) * m);
  std::vector<Eigen::Vector2d> w{Eigen::Vector2d::Zero()};
  Eigen::Vector3d q(0.0, 0.0, psi0);  // x, y, ψ
  auto f = [&](double s, const Eigen::Vector3d& v) {
    return Eigen::Vector3d(std::cos(v.z()), std::sin(v.z()), profileCurvature(pieces, s));
  };
  for (int i = 0; i < n * m; ++i) {
    const double s = i * ds;
    const Eigen::Vector3d k1 = f(s, q);
    const Eigen::Vector3d k2 = f(s + 0.5 * ds, q + 0.5 * ds * k1);
    const Eigen::Vector3d k3 = f(s + 0.5 * ds, q + 0.5 * ds * k2);
    const Eigen::Vector3d k4 = f(s + ds, q + ds * k3);
    q += (ds / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    if ((i + 1) % m == 0) w.push_back(q.head<2>());
  }
  if (end) *end = q.head<2>();
  if (closed) w.pop_back();  // the end is the start again
  return w;
}

// A figure eight of two 270° turns (radius 5.5 m, curvature ramps of 3 m) joined by straights
// that cross at the origin at ±45°. Each half is symmetric about the x axis when the straight
// has the length ℓ that brings the middle of the turn onto it, so the curve closes.
Path2dPtr figureEight() {
  const double R = 5.5, ramp = 3.0, phi = kPi / 4.0, turn = kPi + 2.0 * phi;
  // y reached by the first half of the (right) turn from heading φ.
  std::vector<Piece> half{{ramp, 0.0, -1.0 / R}, {0.5 * (turn * R - ramp), -1.0 / R, -1.0 / R}};
  Eigen::Vector2d halfEnd;
  integrateProfile(half, phi, 0.05, false, &halfEnd);
  const double l = -halfEnd.y() / std::sin(phi);
  std::vector<Piece> p{{l, 0.0, 0.0}};
  addTurn(p, -turn, R, ramp);
  p.push_back({2.0 * l, 0.0, 0.0});
  addTurn(p, turn, R, ramp);
  p.push_back({l, 0.0, 0.0});
  return std::make_shared<const Path2d>(integrateProfile(p, phi, 1.5, true), true, "figure-eight");
}

// An S: straight, a 180° left turn of radius 4.5 m, straight back, a 180° right turn,
// straight; curvature ramps of 3 m; centred on the origin.
Path2dPtr sCurve() {
  const double R = 4.5, ramp = 3.0;
  std::vector<Piece> p{{8.0, 0.0, 0.0}};
  addTurn(p, kPi, R, ramp);
  p.push_back({6.0, 0.0, 0.0});
  addTurn(p, -kPi, R, ramp);
  p.push_back({8.0, 0.0, 0.0});
  std::vector<Eigen::Vector2d> w = integrateProfile(p, 0.0, 1.5, false);
  Eigen::AlignedBox2d box;
  for (const Eigen::Vector2d& q : w) box.extend(q);
  const Eigen::Vector2d centre = box.center();
  for (Eigen::Vector2d& q : w) q -= centre;
  return std::make_shared<const Path2d>(std::move(w), false, "s-curve");
}

// r(θ) = 26 + 4 cos 3θ + 2.5 sin(2θ + 0.3), 64 waypoints, counter-clockwise.
Path2dPtr roadLoop() {
  std::vector<Eigen::Vector2d> w;
  const int n = 64;
  for (int k = 0; k < n; ++k) {
    const double th = 2.0 * kPi * k / n;
    const double r = 26.0 + 4.0 * std::cos(3.0 * th) + 2.5 * std::sin(2.0 * th + 0.3);
    w.emplace_back(r * std::cos(th), r * std::sin(th));
  }
  return std::make_shared<const Path2d>(std::move(w), true, "road-loop");
}

// `# closed: <bool>` comment lines of a path file.
std::optional<bool> closedDirective(std::string_view contents, const std::string& file) {
  detail::LineSplitter lines(contents);
  std::string_view raw;
  int seenAt = 0;
  std::optional<bool> value;
  while (lines.next(raw)) {
    const int lineNo = lines.lineNumber();
    std::string_view line = trim(raw);
    if (line.empty() || line.front() != '#') continue;
    line.remove_prefix(1);
    const std::string text = lower(trim(line));
    if (text.rfind("closed", 0) != 0) continue;
    std::string_view rest = trim(std::string_view(text).substr(6));
    if (rest.empty() || (rest.front() != ':' && rest.front() != '=')) continue;  // prose
    rest = trim(rest.substr(1));
    bool v = false;
    if (rest == "true" || rest == "yes" || rest == "1") {
      v = true;
    } else if (rest == "false" || rest == "no" || rest == "0") {
      v = false;
    } else {
      throw ConfigError(file + ":" + std::to_string(lineNo) + ": closed: " + detail::quote(rest) +
                        " is not true or false (also yes/no/1/0)");
    }
    if (value && *value != v) {
      throw ConfigError(file + ":" + std::to_string(lineNo) + ": closed: contradicts line " +
                        std::to_string(seenAt));
    }
    value = v;
    seenAt = lineNo;
  }
  return value;
}

}  // namespace

std::vector<std::string> pathNames() {
  return {"figure-eight", "s-curve", "road-loop"};
}

Path2dPtr makePath(const std::string& name) {
  if (name == "figure-eight") return figureEight();
  if (name == "s-curve") return sCurve();
  if (name == "road-loop") return roadLoop();
  std::error_code ec;
  if (std::filesystem::is_regular_file(name, ec)) return readPathFile(name);
  throw ConfigError("unknown path '" + name + "': not a file, and not one of " + join(pathNames()) +
                    ommpc::detail::didYouMean(name, pathNames()));
}

namespace {

/// Largest turn between consecutive chords a path file may have: a reversal (cusp) beyond it
/// cannot be driven forwards (docs/ugv-reference.md).
constexpr double kMaxChordTurnDeg = 150.0;

Path2dPtr pathFromText(std::string_view text, const std::string& file,
                       const Path2d::Options& options, const CsvLimits& limits) {
  const CsvTable table = parseNumericCsv(text, file, limits);
  const std::string header = table.where(-1);
  const int cx = table.find({"x", "p.x", "px", "p_x"});
  const int cy = table.find({"y", "p.y", "py", "p_y"});
  if (cx < 0 || cy < 0) {
    throw ConfigError(header + ": missing required column '" + std::string(cx < 0 ? "x" : "y") +
                      "' (aliases p." + (cx < 0 ? "x, px, p_x" : "y, py, p_y") + ")");
  }
  table.rejectOthers({cx, cy}, "x (p.x, px, p_x), y (p.y, py, p_y)");
  const bool closed = closedDirective(text, file).value_or(false);
  const int K = table.rowCount();
  const int minimum = closed ? 3 : 2;
  if (K < minimum) {
    throw ConfigError(file + ": " + std::to_string(K) + " waypoint row(s); " +
                      (closed ? "a closed" : "an open") + " path needs at least " +
                      std::to_string(minimum));
  }
  std::vector<Eigen::Vector2d> w(K);
  double scale = 1.0;
  for (int r = 0; r < K; ++r) {
    w[r] = Eigen::Vector2d(table.at(r, cx), table.at(r, cy));
    scale = std::max(scale, w[r].cwiseAbs().maxCoeff());
  }
  if (!(scale <= 1e15)) {
    throw ConfigError(table.where(0) + ": coordinates up to " + std::to_string(scale) +
                      " m are beyond the resolution of the path (at most 1e15 m)");
  }
  for (int r = 1; r < K + (closed ? 1 : 0); ++r) {
    const int q = r % K;
    if ((w[q] - w[r - 1]).norm() > 1e-9 * scale) continue;
    if (q == 0) {
      throw ConfigError(table.where(K - 1) + ": the last waypoint repeats the first (line " +
                        std::to_string(table.lines[0]) +
                        "); a closed path closes itself: do not repeat the first point");
    }
    throw ConfigError(table.where(q) + ": waypoint repeats the previous one (line " +
                      std::to_string(table.lines[r - 1]) + ")");
  }
  // Reversals: the chords into and out of a waypoint turning by more than kMaxChordTurnDeg.
  const double cosMax = std::cos(kMaxChordTurnDeg * kPi / 180.0);
  const int corners = closed ? K : K - 2;
  for (int c = 0; c < corners; ++c) {
    const int r = closed ? c : c + 1;  // the waypoint at the corner
    const Eigen::Vector2d in = w[r] - w[(r + K - 1) % K], out = w[(r + 1) % K] - w[r];
    const double cosTurn = in.dot(out) / (in.norm() * out.norm());
    if (cosTurn < cosMax) {
      const double deg = std::acos(std::clamp(cosTurn, -1.0, 1.0)) * 180.0 / kPi;
      throw ConfigError(table.where(r) + ": the path reverses at this waypoint (it turns by " +
                        std::to_string(static_cast<int>(std::lround(deg))) +
                        " degrees between lines " + std::to_string(table.lines[(r + K - 1) % K]) +
                        " and " + std::to_string(table.lines[(r + 1) % K]) +
                        "): a cusp the vehicle cannot drive forwards; turns sharper than " +
                        std::to_string(static_cast<int>(kMaxChordTurnDeg)) +
                        " degrees need more waypoints around the corner");
    }
  }
  Path2d::Options named = options;
  named.sourceLines.assign(table.lines.begin(), table.lines.begin() + K);
  try {
    return std::make_shared<const Path2d>(std::move(w), closed,
                                          std::filesystem::path(file).filename().string(), named);
  } catch (const ConfigError& e) {
    throw ConfigError(file + ": " + e.what());
  }
}

}  // namespace

Path2dPtr readPathFile(const std::string& file, const Path2d::Options& options,
                       const CsvLimits& limits) {
  options.validate();
  try {
    const std::string text = detail::readInputFile(
        file, file, limits.maxBytes, "CsvLimits::maxBytes",
        [&](const std::string& why) { return file + ": cannot open file (" + why + ")"; });
    return pathFromText(text, file, options, limits);
  } catch (const std::bad_alloc&) {
    throw ConfigError(file + ": out of memory while reading the path (see CsvLimits)");
  }
}

Path2dPtr parsePathCsv(std::string_view text, const std::string& name,
                       const Path2d::Options& options, const CsvLimits& limits) {
  options.validate();
  return pathFromText(text, name, options, limits);
}

}  // namespace ommpc::reference
