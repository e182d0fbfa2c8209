#include "ommpc/surfaces/grid.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <new>
#include <sstream>

#include "../util/input.hpp"
#include "../util/text.hpp"
#include "ommpc/errors.hpp"

namespace ommpc::surfaces {

namespace {
using detail::formatNumber;
using detail::trim;

std::string inFile(const std::string& path) {
  return "file '" + path + "'";
}
std::string atLine(const std::string& path, int line) {
  return inFile(path) + ", line " + std::to_string(line);
}

/// Hermite data [p(0), p(1), p'(0), p'(1)] → power coefficients [a0, a1, a2, a3].
Eigen::Matrix4d hermiteToPower() {
  Eigen::Matrix4d A;
  A << 1, 0, 0, 0,    //
      0, 0, 1, 0,     //
      -3, 3, -2, -1,  //
      2, -2, 1, 1;
  return A;
}

}  // namespace

// ---- ElevationGrid -------------------------------------------------------------------------

Eigen::AlignedBox2d ElevationGrid::box() const {
  return Eigen::AlignedBox2d(origin, origin + Eigen::Vector2d((nx() - 1) * dx, (ny() - 1) * dy));
}

void ElevationGrid::validate(const std::string& source) const {
  if (!origin.allFinite()) throw ConfigError(source + ": the origin must be finite");
  if (!std::isfinite(dx) || !(dx > 0.0) || !std::isfinite(dy) || !(dy > 0.0)) {
    throw ConfigError(source + ": the spacings must be positive and finite (dx = " +
                      formatNumber(dx) + ", dy = " + formatNumber(dy) + ")");
  }
  if (nx() < 4 || ny() < 4) {
    throw ConfigError(source + ": " + std::to_string(nx()) + " x " + std::to_string(ny()) +
                      " nodes (nx x ny); a C2 cubic spline needs at least 4 per axis");
  }
  for (int j = 0; j < ny(); ++j) {
    for (int i = 0; i < nx(); ++i) {
      if (!std::isfinite(heights(j, i))) {
        throw ConfigError(source + ": the height at node (i, j) = (" + std::to_string(i) + ", " +
                          std::to_string(j) + ") is not finite");
      }
    }
  }
}

// ---- spline --------------------------------------------------------------------------------

Eigen::MatrixXd splineSlopes(const Eigen::MatrixXd& values, double h, SplineEnd end) {
  const Eigen::Index n = values.rows();
  const Eigen::Index m = values.cols();
  if (n < 4) throw ConfigError("splineSlopes: a cubic spline needs at least 4 nodes");
  if (!(h > 0.0) || !std::isfinite(h)) throw ConfigError("splineSlopes: spacing must be > 0");
  // δ_k = (y_{k+1} − y_k)/h, k = 0 … n−2.
  const Eigen::MatrixXd d = (values.bottomRows(n - 1) - values.topRows(n - 1)) / h;
  // Tridiagonal rows a m_{k−1} + b m_k + c m_{k+1} = r_k.
  Eigen::VectorXd a = Eigen::VectorXd::Constant(n, 1.0), b = Eigen::VectorXd::Constant(n, 4.0),
                  c = Eigen::VectorXd::Constant(n, 1.0);
  Eigen::MatrixXd r(n, m);
  for (Eigen::Index k = 1; k + 1 < n; ++k) r.row(k) = 3.0 * (d.row(k - 1) + d.row(k));
  a[0] = 0.0;
  c[n - 1] = 0.0;
  if (end == SplineEnd::NotAKnot) {
    // s''' continuous at node 1, combined with the C² row of node 1: m0 + 2 m1 = (5δ0 + δ1)/2.
    b[0] = 1.0;
    c[0] = 2.0;
    r.row(0) = 0.5 * (5.0 * d.row(0) + d.row(1));
    a[n - 1] = 2.0;
    b[n - 1] = 1.0;
    r.row(n - 1) = 0.5 * (5.0 * d.row(n - 2) + d.row(n - 3));
  } else {
    // s'' = 0 at both ends: 2 m0 + m1 = 3 δ0.
    b[0] = 2.0;
    c[0] = 1.0;
    r.row(0) = 3.0 * d.row(0);
    a[n - 1] = 1.0;
    b[n - 1] = 2.0;
    r.row(n - 1) = 3.0 * d.row(n - 2);
  }
  // Thomas algorithm, all right-hand sides at once (the matrix is the same for every column).
  Eigen::VectorXd cp(n);
  cp[0] = c[0] / b[0];
  r.row(0) /= b[0];
  for (Eigen::Index k = 1; k < n; ++k) {
    const double den = b[k] - a[k] * cp[k - 1];
    cp[k] = c[k] / den;
    r.row(k) = (r.row(k) - a[k] * r.row(k - 1)) / den;
  }
  for (Eigen::Index k = n - 2; k >= 0; --k) r.row(k) -= cp[k] * r.row(k + 1);
  return r;
}

// ---- GridSurface ---------------------------------------------------------------------------

GridSurface::GridSurface(ElevationGrid grid, SplineEnd end, std::string name)
    : grid_(std::move(grid)), end_(end), name_(std::move(name)) {
  grid_.validate("grid surface '" + name_ + "'");
  box_ = grid_.box();
  const int nx = grid_.nx(), ny = grid_.ny();
  const Eigen::MatrixXd& Z = grid_.heights;
  // Slopes of the tensor-product spline at the nodes, scaled to the unit cell.
  const Eigen::MatrixXd Fu = splineSlopes(Z.transpose(), grid_.dx, end).transpose() * grid_.dx;
  const Eigen::MatrixXd Fv = splineSlopes(Z, grid_.dy, end) * grid_.dy;
  const Eigen::MatrixXd Fuv = splineSlopes(Fu, grid_.dy, end) * grid_.dy;
  const Eigen::Matrix4d A = hermiteToPower();
  coeffs_.resize(static_cast<std::size_t>(nx - 1) * static_cast<std::size_t>(ny - 1));
  for (int j = 0; j + 1 < ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      Eigen::Matrix4d G;  // rows: u data [0, 1, d0, d1], columns: v data
      for (int s = 0; s < 2; ++s) {
        for (int t = 0; t < 2; ++t) {
          G(s, t) = Z(j + t, i + s);
          G(s, 2 + t) = Fv(j + t, i + s);
          G(2 + s, t) = Fu(j + t, i + s);
          G(2 + s, 2 + t) = Fuv(j + t, i + s);
        }
      }
      coeffs_[static_cast<std::size_t>(j) * (nx - 1) + i] = A * G * A.transpose();
    }
  }
}

int GridSurface::locate(const Eigen::Vector2d& xy, double& u, double& v) const {
  const int nx = grid_.nx(), ny = grid_.ny();
  const double tx = (xy.x() - grid_.origin.x()) / grid_.dx;
  const double ty = (xy.y() - grid_.origin.y()) / grid_.dy;
  const int i = std::clamp(static_cast<int>(std::floor(tx)), 0, nx - 2);
  const int j = std::clamp(static_cast<int>(std::floor(ty)), 0, ny - 2);
  u = tx - i;
  v = ty - j;
  return j * (nx - 1) + i;
}

double GridSurface::height(const Eigen::Vector2d& xy) const {
  requireInside(xy, "GridSurface::height");
  double u, v;
  const Eigen::Matrix4d& C = coeffs_[static_cast<std::size_t>(locate(xy, u, v))];
  const Eigen::Vector4d pu(1.0, u, u * u, u * u * u), pv(1.0, v, v * v, v * v * v);
  return pu.dot(C * pv);
}

SurfaceLocal GridSurface::evaluate(const Eigen::Vector2d& xy) const {
  requireInside(xy, "GridSurface::evaluate");
  double u, v;
  const Eigen::Matrix4d& C = coeffs_[static_cast<std::size_t>(locate(xy, u, v))];
  const Eigen::Vector4d pu(1.0, u, u * u, u * u * u), pv(1.0, v, v * v, v * v * v);
  const Eigen::Vector4d du(0.0, 1.0, 2.0 * u, 3.0 * u * u), dv(0.0, 1.0, 2.0 * v, 3.0 * v * v);
  const Eigen::Vector4d ddu(0.0, 0.0, 2.0, 6.0 * u), ddv(0.0, 0.0, 2.0, 6.0 * v);
  const Eigen::Vector4d Cpv = C * pv, Cdv = C * dv, Cddv = C * ddv;
  const double ix = 1.0 / grid_.dx, iy = 1.0 / grid_.dy;
  SurfaceLocal L;
  L.height = pu.dot(Cpv);
  L.gradient = Eigen::Vector2d(du.dot(Cpv) * ix, pu.dot(Cdv) * iy);
  const double hxy = du.dot(Cdv) * ix * iy;
  L.hessian << ddu.dot(Cpv) * ix * ix, hxy, hxy, pu.dot(Cddv) * iy * iy;
  return L;
}

// ---- CSV -----------------------------------------------------------------------------------

namespace {

/// Numbers separated by commas and/or blanks (header values).
std::vector<double> parseHeaderNumbers(std::string_view s, const std::string& path, int line,
                                       const char* key) {
  std::vector<double> out;
  std::string field;
  std::string text(s);
  std::replace(text.begin(), text.end(), ',', ' ');
  std::istringstream is(text);
  while (is >> field) {
    double v;
    if (!detail::parseNumber(trim(field), v) || !std::isfinite(v)) {
      throw ConfigError(atLine(path, line) + ": '" + key + "' value " + detail::quote(field) +
                        " is not a finite number");
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace

ElevationGrid loadElevationCsv(const std::string& path, const GridLimits& limits) {
  try {
    const std::string text = detail::readInputFile(
        path, inFile(path), limits.maxBytes, "GridLimits::maxBytes", [&](const std::string& why) {
          return inFile(path) + ": cannot be opened for reading (" + why + ")";
        });
    return parseElevationCsv(text, path, limits);
  } catch (const std::bad_alloc&) {
    throw ConfigError(inFile(path) + ": out of memory while reading the grid (see GridLimits)");
  }
}

ElevationGrid parseElevationCsv(std::string_view contents, const std::string& path,
                                const GridLimits& limits) {
  ElevationGrid g;
  bool haveOrigin = false, haveSpacing = false;
  std::vector<std::vector<double>> rows;
  long long nodes = 0;
  int firstDataLine = 0;
  detail::LineSplitter lines(contents);
  std::string_view text;
  while (lines.next(text)) {
    const int line = lines.lineNumber();
    const std::string_view t = trim(text);
    if (t.empty()) continue;
    if (t.front() == '#') {
      const std::string_view body = trim(t.substr(1));
      for (const char* key : {"origin:", "spacing:"}) {
        const std::string_view k(key);
        if (body.substr(0, k.size()) != k) continue;
        const std::vector<double> v = parseHeaderNumbers(body.substr(k.size()), path, line, key);
        if (k == "origin:") {
          if (v.size() != 2) {
            throw ConfigError(atLine(path, line) + ": 'origin:' needs two numbers x0, y0");
          }
          g.origin = Eigen::Vector2d(v[0], v[1]);
          haveOrigin = true;
        } else {
          if (v.size() != 1 && v.size() != 2) {
            throw ConfigError(atLine(path, line) + ": 'spacing:' needs dx or dx, dy");
          }
          g.dx = v[0];
          g.dy = v.size() == 2 ? v[1] : v[0];
          if (!(g.dx > 0.0) || !(g.dy > 0.0)) {
            throw ConfigError(atLine(path, line) + ": the spacing must be positive");
          }
          haveSpacing = true;
        }
      }
      continue;
    }
    std::vector<double> row;
    if (!rows.empty()) row.reserve(rows.front().size());
    std::size_t start = 0;
    int column = 0;
    while (true) {
      if (++nodes > limits.maxNodes) {
        throw ConfigError(atLine(path, line) + ": more than " + std::to_string(limits.maxNodes) +
                          " heights, the limit GridLimits::maxNodes (raise it for larger grids)");
      }
      const std::size_t comma = t.find(',', start);
      const std::string_view field =
          t.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
      ++column;
      double v;
      if (trim(field).empty()) {
        throw ConfigError(atLine(path, line) + ", column " + std::to_string(column) +
                          ": empty field");
      }
      if (!detail::parseNumber(trim(field), v)) {
        throw ConfigError(atLine(path, line) + ", column " + std::to_string(column) + ": " +
                          detail::quote(trim(field)) + " is not a number");
      }
      if (!std::isfinite(v)) {
        throw ConfigError(atLine(path, line) + ", column " + std::to_string(column) + ": height " +
                          detail::quote(trim(field)) + " is not finite");
      }
      row.push_back(v);
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (rows.empty()) {
      firstDataLine = line;
    } else if (row.size() != rows.front().size()) {
      throw ConfigError(atLine(path, line) + ": ragged rows: " + std::to_string(row.size()) +
                        " values, but line " + std::to_string(firstDataLine) + " has " +
                        std::to_string(rows.front().size()));
    }
    rows.push_back(std::move(row));
  }
  if (!haveOrigin) throw ConfigError(inFile(path) + ": missing header line '# origin: x0, y0'");
  if (!haveSpacing) throw ConfigError(inFile(path) + ": missing header line '# spacing: dx, dy'");
  if (rows.empty()) throw ConfigError(inFile(path) + ": no height rows");
  g.heights.resize(static_cast<Eigen::Index>(rows.size()),
                   static_cast<Eigen::Index>(rows.front().size()));
  for (std::size_t j = 0; j < rows.size(); ++j) {
    for (std::size_t i = 0; i < rows[j].size(); ++i) {
      g.heights(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) = rows[j][i];
    }
  }
  g.validate(inFile(path));
  return g;
}

void saveElevationCsv(const std::string& path, const ElevationGrid& grid) {
  grid.validate("saveElevationCsv");
  std::ofstream out(path);
  if (!out) throw ConfigError(inFile(path) + ": cannot be opened for writing");
  out.precision(17);
  out << "# ommpc elevation grid: rows = y (first row y = y0), columns = x\n";
  out << "# origin: " << grid.origin.x() << ", " << grid.origin.y() << "\n";
  out << "# spacing: " << grid.dx << ", " << grid.dy << "\n";
  for (int j = 0; j < grid.ny(); ++j) {
    for (int i = 0; i < grid.nx(); ++i) out << (i ? ", " : "") << grid.heights(j, i);
    out << "\n";
  }
  if (!out) throw ConfigError(inFile(path) + ": write error");
}

// ---- PGM -----------------------------------------------------------------------------------

void PgmOptions::validate() const {
  if (!std::isfinite(scale) || scale == 0.0) {
    throw ConfigError("PGM options: scale (metres per count) must be finite and non-zero");
  }
  if (!std::isfinite(offset)) throw ConfigError("PGM options: offset must be finite");
  if (!origin.allFinite()) throw ConfigError("PGM options: origin must be finite");
  if (!std::isfinite(dx) || !(dx > 0.0) || !std::isfinite(dy) || !(dy > 0.0)) {
    throw ConfigError("PGM options: spacings dx, dy must be positive and finite");
  }
}

namespace {

/// A cursor over the PGM bytes that knows the line it is on.
struct PgmReader {
  std::string_view data;
  const std::string& path;
  std::size_t pos = 0;
  int line = 1;

  [[noreturn]] void fail(const std::string& what) const {
    throw ConfigError(atLine(path, line) + ": " + what);
  }
  static bool isSpace(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
  }
  /// Skips blanks and '#' comments.
  void skipSpace() {
    while (pos < data.size()) {
      const char c = data[pos];
      if (c == '#') {
        while (pos < data.size() && data[pos] != '\n') ++pos;
      } else if (isSpace(c)) {
        if (c == '\n') ++line;
        ++pos;
      } else {
        break;
      }
    }
  }
  /// The next whitespace-delimited token (empty at the end).
  std::string_view token() {
    skipSpace();
    const std::size_t b = pos;
    while (pos < data.size() && !isSpace(data[pos]) && data[pos] != '#') ++pos;
    return data.substr(b, pos - b);
  }
  long long integer(const char* what, long long lo, long long hi) {
    const std::string_view t = token();
    if (t.empty()) fail(std::string("bad PGM header: missing ") + what);
    long long v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size()) {
      fail(std::string("bad PGM header: ") + what + " " + detail::quote(t) + " is not an integer");
    }
    if (v < lo || v > hi) {
      fail(std::string("bad PGM header: ") + what + " " + std::to_string(v) + " is outside [" +
           std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v;
  }
};

}  // namespace

ElevationGrid loadElevationPgm(const std::string& path, const PgmOptions& options) {
  options.validate();
  try {
    const std::string data = detail::readInputFile(
        path, inFile(path), options.limits.maxBytes, "PgmOptions::limits.maxBytes",
        [&](const std::string& why) {
          return inFile(path) + ": cannot be opened for reading (" + why + ")";
        });
    return parseElevationPgm(data, path, options);
  } catch (const std::bad_alloc&) {
    throw ConfigError(inFile(path) + ": out of memory while reading the image (see GridLimits)");
  }
}

ElevationGrid parseElevationPgm(std::string_view data, const std::string& path,
                                const PgmOptions& options) {
  options.validate();
  PgmReader rd{data, path};
  if (data.size() < 2 || data[0] != 'P' || (data[1] != '5' && data[1] != '2')) {
    rd.fail("bad PGM header: expected magic 'P5' (binary) or 'P2' (ASCII)");
  }
  const bool binary = data[1] == '5';
  rd.pos = 2;
  if (rd.pos < data.size() && !PgmReader::isSpace(data[rd.pos]) && data[rd.pos] != '#') {
    rd.fail("bad PGM header: expected whitespace after the magic number");
  }
  const long long w = rd.integer("width", 1, 1 << 20);
  const long long h = rd.integer("height", 1, 1 << 20);
  const long long maxval = rd.integer("maxval", 1, 65535);
  const long long count = w * h;
  if (count > options.limits.maxNodes) {
    rd.fail("a " + std::to_string(w) + " x " + std::to_string(h) + " image has more than " +
            std::to_string(options.limits.maxNodes) +
            " samples, the limit PgmOptions::limits.maxNodes (raise it for larger maps)");
  }
  const int bytesPerSample = maxval < 256 ? 1 : 2;
  // Refuse sizes the file cannot hold before allocating anything.
  const long long minBytes = binary ? count * bytesPerSample : 2 * count - 1;
  if (static_cast<long long>(data.size()) - static_cast<long long>(rd.pos) < minBytes) {
    rd.fail("PGM pixel data truncated: a " + std::to_string(w) + " x " + std::to_string(h) +
            " image needs " + (binary ? std::to_string(minBytes) + " bytes" : "more samples") +
            ", the file is too short");
  }
  ElevationGrid g;
  g.origin = options.origin;
  g.dx = options.dx;
  g.dy = options.dy;
  g.heights.resize(static_cast<Eigen::Index>(h), static_cast<Eigen::Index>(w));
  auto store = [&](long long k, long long value) {
    const long long r = k / w, i = k % w;
    const long long j = options.top_row_is_max_y ? h - 1 - r : r;
    g.heights(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) =
        options.offset + options.scale * static_cast<double>(value);
  };
  if (binary) {
    // Exactly one whitespace byte separates maxval from the raster.
    if (rd.pos >= data.size() || !PgmReader::isSpace(data[rd.pos])) {
      rd.fail("bad PGM header: expected one whitespace byte after maxval");
    }
    ++rd.pos;
    if (static_cast<long long>(data.size() - rd.pos) < minBytes) {
      rd.fail("PGM pixel data truncated: expected " + std::to_string(minBytes) + " bytes, found " +
              std::to_string(data.size() - rd.pos));
    }
    const auto* p = reinterpret_cast<const unsigned char*>(data.data() + rd.pos);
    for (long long k = 0; k < count; ++k) {
      const long long value =
          bytesPerSample == 1 ? p[k] : (static_cast<long long>(p[2 * k]) << 8) | p[2 * k + 1];
      if (value > maxval) {
        throw ConfigError(inFile(path) + ": sample " + std::to_string(k) + " = " +
                          std::to_string(value) + " exceeds maxval " + std::to_string(maxval));
      }
      store(k, value);
    }
    const std::size_t end = rd.pos + static_cast<std::size_t>(minBytes);
    if (end < data.size()) {
      throw ConfigError(inFile(path) + ": " + std::to_string(data.size() - end) +
                        " bytes after the " + std::to_string(w) + " x " + std::to_string(h) +
                        " raster (a second image?); only single-image PGM files are read");
    }
  } else {
    for (long long k = 0; k < count; ++k) {
      const std::string_view t = rd.token();
      if (t.empty()) {
        rd.fail("PGM pixel data truncated: found " + std::to_string(k) + " of " +
                std::to_string(count) + " samples");
      }
      long long value = 0;
      const auto r = std::from_chars(t.data(), t.data() + t.size(), value);
      if (r.ec != std::errc() || r.ptr != t.data() + t.size() || value < 0) {
        rd.fail("PGM sample " + detail::quote(t) + " is not a non-negative integer");
      }
      if (value > maxval) {
        rd.fail("PGM sample " + std::to_string(value) + " exceeds maxval " +
                std::to_string(maxval));
      }
      store(k, value);
    }
    if (!rd.token().empty()) {
      rd.fail("more PGM samples than width x height = " + std::to_string(count));
    }
  }
  g.validate(inFile(path));
  return g;
}

// ---- convenience ---------------------------------------------------------------------------

std::shared_ptr<const GridSurface> loadGridSurfaceCsv(const std::string& path, SplineEnd end,
                                                      const GridLimits& limits) {
  ElevationGrid grid = loadElevationCsv(path, limits);
  try {
    return std::make_shared<GridSurface>(std::move(grid), end,
                                         std::filesystem::path(path).filename().string());
  } catch (const std::bad_alloc&) {
    throw ConfigError(inFile(path) + ": out of memory building the surface (see GridLimits)");
  }
}

std::shared_ptr<const GridSurface> loadGridSurfacePgm(const std::string& path,
                                                      const PgmOptions& options, SplineEnd end) {
  ElevationGrid grid = loadElevationPgm(path, options);
  try {
    return std::make_shared<GridSurface>(std::move(grid), end,
                                         std::filesystem::path(path).filename().string());
  } catch (const std::bad_alloc&) {
    throw ConfigError(inFile(path) + ": out of memory building the surface (see GridLimits)");
  }
}

}  // namespace ommpc::surfaces
