#include "ommpc/surfaces/point_cloud.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <new>
#include <sstream>
#include <vector>

#include "../util/input.hpp"
#include "../util/text.hpp"
#include "ommpc/errors.hpp"

namespace ommpc::surfaces {

namespace {
using detail::formatNumber;

std::string inFile(const std::string& path) {
  return "file '" + path + "'";
}
std::string atLine(const std::string& path, int line) {
  return inFile(path) + ", line " + std::to_string(line);
}

std::vector<std::string_view> splitTokens(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t p = 0;
  while (p < s.size()) {
    while (p < s.size() && (s[p] == ' ' || s[p] == '\t' || s[p] == '\r' || s[p] == ',')) ++p;
    const std::size_t b = p;
    while (p < s.size() && !(s[p] == ' ' || s[p] == '\t' || s[p] == '\r' || s[p] == ',')) ++p;
    if (p > b) out.push_back(s.substr(b, p - b));
  }
  return out;
}

PointCloud toCloud(const std::vector<Eigen::Vector3d>& pts) {
  PointCloud c(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t k = 0; k < pts.size(); ++k) c.col(static_cast<Eigen::Index>(k)) = pts[k];
  return c;
}

bool isPlyScalarType(std::string_view t) {
  static const char* const kTypes[] = {"char",  "uchar",  "short",   "ushort", "int",   "uint",
                                       "float", "double", "int8",    "uint8",  "int16", "uint16",
                                       "int32", "uint32", "float32", "float64"};
  for (const char* k : kTypes) {
    if (t == k) return true;
  }
  return false;
}

struct PlyProperty {
  std::string name;
  bool list = false;
};
struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

}  // namespace

// ---- readers -------------------------------------------------------------------------------

PointCloud loadPly(const std::string& path, const PointCloudLimits& limits) {
  try {
    const std::string text = detail::readInputFile(
        path, inFile(path), limits.maxBytes, "PointCloudLimits::maxBytes",
        [&](const std::string& why) {
          return inFile(path) + ": cannot be opened for reading (" + why + ")";
        });
    return parsePly(text, path, limits);
  } catch (const std::bad_alloc&) {
    throw ConfigError(inFile(path) +
                      ": out of memory while reading the cloud (see PointCloudLimits)");
  }
}

PointCloud parsePly(std::string_view contents, const std::string& path,
                    const PointCloudLimits& limits) {
  detail::LineSplitter lines(contents);
  std::string_view text;
  int line = 0;
  auto next = [&]() -> bool {
    if (!lines.next(text)) return false;
    line = lines.lineNumber();
    return true;
  };
  if (!next() || text != "ply") {
    throw ConfigError(atLine(path, 1) + ": not a PLY file (the first line must be 'ply')");
  }
  std::vector<PlyElement> elements;
  bool haveFormat = false, haveEnd = false;
  while (next()) {
    const std::vector<std::string_view> t = splitTokens(text);
    if (t.empty()) continue;
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "end_header") {
      haveEnd = true;
      break;
    }
    if (t[0] == "format") {
      if (t.size() != 3) throw ConfigError(atLine(path, line) + ": malformed 'format' line");
      if (t[1] != "ascii") {
        throw ConfigError(atLine(path, line) + ": PLY format " + detail::quote(t[1]) +
                          " is not supported (only 'ascii 1.0'; convert binary files first)");
      }
      if (t[2] != "1.0") {
        throw ConfigError(atLine(path, line) + ": PLY version " + detail::quote(t[2]) +
                          " is not supported (only 1.0)");
      }
      haveFormat = true;
    } else if (t[0] == "element") {
      long long n = -1;
      if (t.size() != 3 ||
          std::from_chars(t[2].data(), t[2].data() + t[2].size(), n).ptr !=
              t[2].data() + t[2].size() ||
          n < 0) {
        throw ConfigError(atLine(path, line) +
                          ": malformed 'element' line (expected 'element <name> <count>')");
      }
      elements.push_back(PlyElement{std::string(t[1]), n, {}});
    } else if (t[0] == "property") {
      if (elements.empty()) {
        throw ConfigError(atLine(path, line) + ": 'property' before any 'element'");
      }
      if (t.size() == 3 && isPlyScalarType(t[1])) {
        elements.back().properties.push_back(PlyProperty{std::string(t[2]), false});
      } else if (t.size() == 5 && t[1] == "list" && isPlyScalarType(t[2]) &&
                 isPlyScalarType(t[3])) {
        elements.back().properties.push_back(PlyProperty{std::string(t[4]), true});
      } else {
        throw ConfigError(atLine(path, line) + ": malformed 'property' line " +
                          detail::quote(text));
      }
    } else {
      throw ConfigError(atLine(path, line) + ": unknown PLY header keyword " + detail::quote(t[0]));
    }
  }
  if (!haveEnd) throw ConfigError(inFile(path) + ": PLY header has no 'end_header'");
  if (!haveFormat) throw ConfigError(inFile(path) + ": PLY header has no 'format' line");
  std::size_t vertexElement = elements.size();
  for (std::size_t e = 0; e < elements.size(); ++e) {
    if (elements[e].name == "vertex") vertexElement = e;
  }
  if (vertexElement == elements.size()) {
    throw ConfigError(inFile(path) + ": PLY header has no 'element vertex'");
  }
  const PlyElement& V = elements[vertexElement];
  if (V.count > limits.maxPoints) {
    throw ConfigError(
        inFile(path) + ": 'element vertex " + std::to_string(V.count) + "' declares more than " +
        std::to_string(limits.maxPoints) +
        " points, the limit PointCloudLimits::maxPoints (raise it for larger clouds)");
  }
  int ix = -1, iy = -1, iz = -1;
  bool hasList = false;
  for (std::size_t p = 0; p < V.properties.size(); ++p) {
    const PlyProperty& q = V.properties[p];
    hasList = hasList || q.list;
    const int idx = static_cast<int>(p);
    if (q.name == "x" || q.name == "y" || q.name == "z") {
      if (q.list) throw ConfigError(inFile(path) + ": vertex property '" + q.name + "' is a list");
      (q.name == "x" ? ix : q.name == "y" ? iy : iz) = idx;
    }
  }
  if (ix < 0 || iy < 0 || iz < 0) {
    throw ConfigError(inFile(path) + ": the vertex element needs properties x, y and z");
  }
  // Skip the instances of the elements before 'vertex' (one per line).
  for (std::size_t e = 0; e < vertexElement; ++e) {
    for (long long k = 0; k < elements[e].count; ++k) {
      if (!next()) {
        throw ConfigError(inFile(path) + ": file ends inside element '" + elements[e].name + "'");
      }
    }
  }
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(static_cast<std::size_t>(std::min<long long>(V.count, 1 << 22)));
  for (long long k = 0; k < V.count; ++k) {
    if (!next()) {
      throw ConfigError(inFile(path) + ": file ends after " + std::to_string(k) + " of " +
                        std::to_string(V.count) + " vertices (line " + std::to_string(line) + ")");
    }
    const std::vector<std::string_view> t = splitTokens(text);
    Eigen::Vector3d p;
    std::size_t pos = 0;
    for (std::size_t q = 0; q < V.properties.size(); ++q) {
      if (V.properties[q].list) {
        long long n = -1;
        if (pos >= t.size() ||
            std::from_chars(t[pos].data(), t[pos].data() + t[pos].size(), n).ptr !=
                t[pos].data() + t[pos].size() ||
            n < 0) {
          throw ConfigError(atLine(path, line) + ": bad list count for vertex property '" +
                            V.properties[q].name + "'");
        }
        pos += 1 + static_cast<std::size_t>(n);
        continue;
      }
      if (pos >= t.size()) {
        pos = t.size() + 1;  // too few values: reported below
        break;
      }
      const int idx = static_cast<int>(q);
      if (idx == ix || idx == iy || idx == iz) {
        double v;
        if (!detail::parseNumber(t[pos], v)) {
          throw ConfigError(atLine(path, line) + ": vertex " + V.properties[q].name + " " +
                            detail::quote(t[pos]) + " is not a number");
        }
        if (!std::isfinite(v)) {
          throw ConfigError(atLine(path, line) + ": vertex " + V.properties[q].name +
                            " is not finite");
        }
        p[idx == ix ? 0 : idx == iy ? 1 : 2] = v;
      }
      ++pos;
    }
    if (pos != t.size()) {
      throw ConfigError(atLine(path, line) + ": vertex " + std::to_string(k) + " has " +
                        std::to_string(t.size()) + " values, the header declares " +
                        (hasList ? "a different number" : std::to_string(V.properties.size())));
    }
    pts.push_back(p);
  }
  // The elements after 'vertex' (one instance a line), then nothing but blank lines.
  for (std::size_t e = vertexElement + 1; e < elements.size(); ++e) {
    for (long long k = 0; k < elements[e].count; ++k) {
      if (!next()) {
        throw ConfigError(inFile(path) + ": file ends inside element '" + elements[e].name + "'");
      }
    }
  }
  while (next()) {
    if (!splitTokens(text).empty()) {
      throw ConfigError(atLine(path, line) + ": data after the " + std::to_string(V.count) +
                        " vertices (and the other elements) the header declares: " +
                        detail::quote(text) + "; fix the count in 'element vertex'");
    }
  }
  return toCloud(pts);
}

PointCloud loadXyz(const std::string& path, const PointCloudLimits& limits) {
  try {
    const std::string text = detail::readInputFile(
        path, inFile(path), limits.maxBytes, "PointCloudLimits::maxBytes",
        [&](const std::string& why) {
          return inFile(path) + ": cannot be opened for reading (" + why + ")";
        });
    return parseXyz(text, path, limits);
  } catch (const std::bad_alloc&) {
    throw ConfigError(inFile(path) +
                      ": out of memory while reading the cloud (see PointCloudLimits)");
  }
}

PointCloud parseXyz(std::string_view contents, const std::string& path,
                    const PointCloudLimits& limits) {
  std::vector<Eigen::Vector3d> pts;
  detail::LineSplitter lines(contents);
  std::string_view text;
  while (lines.next(text)) {
    const int line = lines.lineNumber();
    std::string_view s(text);
    const std::size_t hash = s.find('#');
    if (hash != std::string_view::npos) s = s.substr(0, hash);
    const std::vector<std::string_view> t = splitTokens(s);
    if (t.empty()) continue;
    if (t.size() < 3) {
      throw ConfigError(atLine(path, line) + ": expected 'x y z', found " +
                        std::to_string(t.size()) + " value(s)");
    }
    Eigen::Vector3d p;
    for (int c = 0; c < 3; ++c) {
      double v;
      if (!detail::parseNumber(t[static_cast<std::size_t>(c)], v)) {
        throw ConfigError(atLine(path, line) + ": " + "xyz"[c] + std::string(" value ") +
                          detail::quote(t[static_cast<std::size_t>(c)]) + " is not a number");
      }
      if (!std::isfinite(v)) {
        throw ConfigError(atLine(path, line) + ": " + "xyz"[c] + std::string(" is not finite"));
      }
      p[c] = v;
    }
    if (static_cast<long long>(pts.size()) >= limits.maxPoints) {
      throw ConfigError(atLine(path, line) + ": more than " + std::to_string(limits.maxPoints) +
                        " points, the limit PointCloudLimits::maxPoints (raise it for larger "
                        "clouds)");
    }
    pts.push_back(p);
  }
  return toCloud(pts);
}

PointCloud loadPointCloud(const std::string& path, const PointCloudLimits& limits) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".ply" ? loadPly(path, limits) : loadXyz(path, limits);
}

// ---- ground fit ----------------------------------------------------------------------------

void GroundFitParams::validate() const {
  auto positive = [](double v, const char* name) {
    if (!std::isfinite(v) || !(v > 0.0)) {
      throw ConfigError(std::string("GroundFitParams: ") + name + " must be positive and finite");
    }
  };
  positive(spacing, "spacing");
  positive(cluster_band, "cluster_band");
  positive(spike_depth, "spike_depth");
  positive(ground_band, "ground_band");
  positive(trim_sigma, "trim_sigma");
  positive(noise_floor, "noise_floor");
  if (!std::isfinite(opening_radius) || !(opening_radius >= 0.0)) {
    throw ConfigError("GroundFitParams: opening_radius must be >= 0 and finite");
  }
  if (!std::isfinite(max_hole_size) || !(max_hole_size >= 0.0)) {
    throw ConfigError("GroundFitParams: max_hole_size must be >= 0 and finite");
  }
  if (min_points < 3) throw ConfigError("GroundFitParams: min_points must be >= 3");
  if (cluster_support < 1) throw ConfigError("GroundFitParams: cluster_support must be >= 1");
  if (max_cells < 16) throw ConfigError("GroundFitParams: max_cells must be >= 16");
  if (smoothing_passes < 0 || smoothing_passes > 100) {
    throw ConfigError("GroundFitParams: smoothing_passes must lie in [0, 100]");
  }
  if (area) {
    if (!area->min().allFinite() || !area->max().allFinite() ||
        !(area->min().x() < area->max().x()) || !(area->min().y() < area->max().y())) {
      throw ConfigError("GroundFitParams: area must be a finite box with min < max");
    }
  }
}

namespace {

constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

/// Felzenszwalb–Huttenlocher 1-D squared distance transform of f (n samples) into d.
void distance1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
                std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  const double inf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -inf;
  z[1] = inf;
  auto meet = [&](int q, int p) {
    return ((f[static_cast<std::size_t>(q)] + double(q) * q) -
            (f[static_cast<std::size_t>(p)] + double(p) * p)) /
           (2.0 * (q - p));
  };
  for (int q = 1; q < n; ++q) {
    double s = meet(q, v[static_cast<std::size_t>(k)]);
    while (s <= z[static_cast<std::size_t>(k)]) {  // z[0] = −∞ stops it
      --k;
      s = meet(q, v[static_cast<std::size_t>(k)]);
    }
    ++k;
    v[static_cast<std::size_t>(k)] = q;
    z[static_cast<std::size_t>(k)] = s;
    z[static_cast<std::size_t>(k) + 1] = inf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[static_cast<std::size_t>(k) + 1] < q) ++k;
    const int p = v[static_cast<std::size_t>(k)];
    d[static_cast<std::size_t>(q)] = double(q - p) * (q - p) + f[static_cast<std::size_t>(p)];
  }
}

/// Squared Euclidean distance (in cells) from every cell to the nearest measured cell.
Eigen::MatrixXd squaredDistanceToMeasured(const Eigen::MatrixXi& measured) {
  const int ny = static_cast<int>(measured.rows()), nx = static_cast<int>(measured.cols());
  const double big = 1e20;
  Eigen::MatrixXd D(ny, nx);
  const int n = std::max(nx, ny);
  std::vector<double> f, d;
  std::vector<int> v(static_cast<std::size_t>(n));
  std::vector<double> z(static_cast<std::size_t>(n) + 1);
  f.resize(static_cast<std::size_t>(ny));
  d.resize(static_cast<std::size_t>(ny));
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) f[static_cast<std::size_t>(j)] = measured(j, i) ? 0.0 : big;
    distance1d(f, d, v, z);
    for (int j = 0; j < ny; ++j) D(j, i) = d[static_cast<std::size_t>(j)];
  }
  f.resize(static_cast<std::size_t>(nx));
  d.resize(static_cast<std::size_t>(nx));
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) f[static_cast<std::size_t>(i)] = D(j, i);
    distance1d(f, d, v, z);
    for (int i = 0; i < nx; ++i) D(j, i) = d[static_cast<std::size_t>(i)];
  }
  return D;
}

double median(std::vector<double>& v) {
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  double r = v[m];
  if (v.size() % 2 == 0) {
    r = 0.5 * (r + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m)));
  }
  return r;
}

/// Minimum or maximum of the known values of `in` over a disc of radius r cells.
Eigen::MatrixXd discFilter(const Eigen::MatrixXd& in, int r, bool minimum) {
  const int ny = static_cast<int>(in.rows()), nx = static_cast<int>(in.cols());
  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(ny, nx, kUnknown);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      double best = kUnknown;
      for (int b = std::max(0, j - r); b <= std::min(ny - 1, j + r); ++b) {
        for (int a = std::max(0, i - r); a <= std::min(nx - 1, i + r); ++a) {
          if ((a - i) * (a - i) + (b - j) * (b - j) > r * r) continue;
          const double v = in(b, a);
          if (std::isnan(v)) continue;
          if (std::isnan(best) || (minimum ? v < best : v > best)) best = v;
        }
      }
      out(j, i) = best;
    }
  }
  return out;
}

/// `in` padded by r cells on every side by odd reflection, f(−k) = 2 f(0) − f(k), along x and
/// then y: planes continue as planes, so the opening below keeps them up to the grid's edges.
Eigen::MatrixXd padOdd(const Eigen::MatrixXd& in, int r) {
  const int ny = static_cast<int>(in.rows()), nx = static_cast<int>(in.cols());
  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(ny + 2 * r, nx + 2 * r, kUnknown);
  out.block(r, r, ny, nx) = in;
  for (int j = r; j < r + ny; ++j) {
    for (int k = 1; k <= r; ++k) {
      const int kk = std::min(k, nx - 1);
      out(j, r - k) = 2.0 * out(j, r) - out(j, r + kk);
      out(j, r + nx - 1 + k) = 2.0 * out(j, r + nx - 1) - out(j, r + nx - 1 - kk);
    }
  }
  for (int i = 0; i < nx + 2 * r; ++i) {
    for (int k = 1; k <= r; ++k) {
      const int kk = std::min(k, ny - 1);
      out(r - k, i) = 2.0 * out(r, i) - out(r + kk, i);
      out(r + ny - 1 + k, i) = 2.0 * out(r + ny - 1, i) - out(r + ny - 1 - kk, i);
    }
  }
  return out;
}

/// The morphological opening (disc minimum, then disc maximum) of the known values, computed on
/// the odd-reflected extension of the grid.
Eigen::MatrixXd opening(const Eigen::MatrixXd& in, int r) {
  const Eigen::MatrixXd padded = padOdd(in, 2 * r);
  const Eigen::MatrixXd open = discFilter(discFilter(padded, r, true), r, false);
  return open.block(2 * r, 2 * r, in.rows(), in.cols());
}

/// Least-squares fit of z to the points q = (u, v, z) (u, v: offsets from the node in spacings)
/// with the quadratic basis 1, u, v, u², uv, v² — exact for quadratic terrain, so there is no
/// curvature bias — falling back to a plane, then to the median, when the points do not determine
/// the coefficients. Returns the value at the node and fills the residuals.
double fitLocal(const std::vector<Eigen::Vector3d>& q, std::vector<double>& res,
                std::vector<double>& scratch) {
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  const double n = static_cast<double>(q.size());
  res.resize(q.size());
  double zmean = 0.0;
  for (const Eigen::Vector3d& p : q) zmean += p.z();
  zmean /= n;
  Matrix6d M = Matrix6d::Zero();
  Vector6d r = Vector6d::Zero();
  for (const Eigen::Vector3d& p : q) {
    const double u = p.x(), v = p.y();
    Vector6d phi;
    phi << 1.0, u, v, u * u, u * v, v * v;
    M.noalias() += phi.lazyProduct(phi.transpose());
    r += phi * (p.z() - zmean);
  }
  M /= n;
  r /= n;
  constexpr double kMinEigen = 1e-3;  // moments in spacings²; a well-spread 3×3 block gives ~0.1
  for (int dim : {6, 3}) {
    if (q.size() < static_cast<std::size_t>(dim + 1)) continue;
    Vector6d c = Vector6d::Zero();
    if (dim == 6) {
      Eigen::SelfAdjointEigenSolver<Matrix6d> eig(M, Eigen::EigenvaluesOnly);
      if (!(eig.eigenvalues()[0] > kMinEigen)) continue;
      c = M.ldlt().solve(r);
    } else {
      const Eigen::Matrix3d M3 = M.topLeftCorner<3, 3>();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M3, Eigen::EigenvaluesOnly);
      if (!(eig.eigenvalues()[0] > kMinEigen)) continue;
      c.head<3>() = M3.ldlt().solve(r.head<3>());
    }
    for (std::size_t k = 0; k < q.size(); ++k) {
      const double u = q[k].x(), v = q[k].y();
      Vector6d phi;
      phi << 1.0, u, v, u * u, u * v, v * v;
      res[k] = q[k].z() - zmean - phi.dot(c);
    }
    return zmean + c[0];
  }
  scratch.clear();
  for (const Eigen::Vector3d& p : q) scratch.push_back(p.z());
  const double m = median(scratch);
  for (std::size_t k = 0; k < q.size(); ++k) res[k] = q[k].z() - m;
  return m;
}

/// Minimum-curvature fill: the unmeasured nodes minimize the discrete thin-plate energy
/// Σ (D_xx z)² + 2 (D_xy z)² + (D_yy z)² (+ 1e-10 Σ (first differences)², which only makes the
/// system definite) with the measured nodes fixed. Planes make every second difference vanish,
/// so a plane is filled exactly (to the 1e-10 term), at the grid's edges too.
void fillHoles(Eigen::MatrixXd& Z, const Eigen::MatrixXi& measured) {
  const int ny = static_cast<int>(Z.rows()), nx = static_cast<int>(Z.cols());
  Eigen::MatrixXi index = Eigen::MatrixXi::Constant(ny, nx, -1);
  int nu = 0;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (!measured(j, i)) index(j, i) = nu++;
    }
  }
  if (nu == 0) return;
  std::vector<Eigen::Triplet<double>> trip;
  std::vector<double> rhs;
  int row = 0;
  struct Term {
    int i, j;
    double w;
  };
  // Adds the row Σ w·z over the terms if it involves an unknown node.
  auto addRow = [&](std::initializer_list<Term> terms) {
    bool unknown = false;
    for (const Term& t : terms) unknown = unknown || index(t.j, t.i) >= 0;
    if (!unknown) return;
    double r = 0.0;
    for (const Term& t : terms) {
      if (index(t.j, t.i) >= 0) {
        trip.emplace_back(row, index(t.j, t.i), t.w);
      } else {
        r -= t.w * Z(t.j, t.i);
      }
    }
    rhs.push_back(r);
    ++row;
  };
  const double s2 = std::sqrt(2.0), eps = 1e-5;  // eps² = 1e-10
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (i > 0 && i + 1 < nx) addRow({{i - 1, j, 1.0}, {i, j, -2.0}, {i + 1, j, 1.0}});
      if (j > 0 && j + 1 < ny) addRow({{i, j - 1, 1.0}, {i, j, -2.0}, {i, j + 1, 1.0}});
      if (i + 1 < nx && j + 1 < ny) {
        addRow({{i, j, s2}, {i + 1, j, -s2}, {i, j + 1, -s2}, {i + 1, j + 1, s2}});
      }
      if (i + 1 < nx) addRow({{i, j, -eps}, {i + 1, j, eps}});
      if (j + 1 < ny) addRow({{i, j, -eps}, {i, j + 1, eps}});
    }
  }
  Eigen::SparseMatrix<double> A(row, nu);
  A.setFromTriplets(trip.begin(), trip.end());
  const Eigen::Map<const Eigen::VectorXd> b(rhs.data(), row);
  const Eigen::SparseMatrix<double> AtA = A.transpose() * A;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(AtA);
  if (solver.info() != Eigen::Success)
    throw Error("fitGround: hole filling failed (factorization)");
  const Eigen::VectorXd u = solver.solve(A.transpose() * b);
  if (solver.info() != Eigen::Success || !u.allFinite()) {
    throw Error("fitGround: hole filling failed (solve)");
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (index(j, i) >= 0) Z(j, i) = u[index(j, i)];
    }
  }
}

/// (1 2 1)/4 along x (axis 0) or y (axis 1), with odd reflection at the edges (keeps lines).
Eigen::MatrixXd binomial(const Eigen::MatrixXd& Z, int axis) {
  const int ny = static_cast<int>(Z.rows()), nx = static_cast<int>(Z.cols());
  const int di = axis == 0 ? 1 : 0, dj = axis == 0 ? 0 : 1;
  Eigen::MatrixXd T(ny, nx);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const bool hasM = i - di >= 0 && j - dj >= 0, hasP = i + di < nx && j + dj < ny;
      const double c = Z(j, i);
      const double m = hasM ? Z(j - dj, i - di) : 2.0 * c - Z(j + dj, i + di);
      const double p = hasP ? Z(j + dj, i + di) : 2.0 * c - Z(j - dj, i - di);
      T(j, i) = 0.25 * (m + 2.0 * c + p);
    }
  }
  return T;
}

/// One smoothing pass: the binomial filter S "twiced" (Tukey), 2S − S², along x then y. It
/// removes the highest frequency like S (response H(2 − H), H = cos²(ω/2)) but reproduces
/// cubics along each axis away from the edges, so the curvature bias of S (h²/4 · F'') is gone.
void smooth(Eigen::MatrixXd& Z) {
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::MatrixXd S = binomial(Z, axis);
    Z = 2.0 * S - binomial(S, axis);
  }
}

}  // namespace

static GroundFit fitGroundImpl(const PointCloud& cloud, const GroundFitParams& P) {
  P.validate();
  for (Eigen::Index k = 0; k < cloud.cols(); ++k) {
    if (!cloud.col(k).allFinite()) {
      throw NonFiniteError("fitGround: point " + std::to_string(k) +
                           " contains a non-finite value (NaN or infinity)");
    }
  }
  const long long minTotal = 16LL * P.min_points;
  if (cloud.cols() < minTotal) {
    throw ConfigError("fitGround: the cloud has " + std::to_string(cloud.cols()) +
                      " points; at least " + std::to_string(minTotal) +
                      " (16 x min_points) are needed");
  }
  Eigen::AlignedBox2d area;
  if (P.area) {
    area = *P.area;
  } else {
    area = Eigen::AlignedBox2d(Eigen::Vector2d(cloud.row(0).minCoeff(), cloud.row(1).minCoeff()),
                               Eigen::Vector2d(cloud.row(0).maxCoeff(), cloud.row(1).maxCoeff()));
  }
  const double h = P.spacing;
  const Eigen::Vector2d size = area.sizes();
  const double cellsX = std::ceil(size.x() / h - 1e-9), cellsY = std::ceil(size.y() / h - 1e-9);
  if (!(cellsX >= 3.0) || !(cellsY >= 3.0)) {
    throw ConfigError("fitGround: the area " + formatNumber(size.x()) + " m x " +
                      formatNumber(size.y()) + " m must span more than 2 spacings (" +
                      formatNumber(h) + " m) per axis: a C2 spline needs 4 nodes");
  }
  if (!((cellsX + 1.0) * (cellsY + 1.0) <= static_cast<double>(P.max_cells))) {
    throw ConfigError("fitGround: the area " + formatNumber(size.x()) + " m x " +
                      formatNumber(size.y()) + " m at a spacing of " + formatNumber(h) +
                      " m needs " + formatNumber((cellsX + 1.0) * (cellsY + 1.0)) +
                      " grid nodes, more than max_cells = " + std::to_string(P.max_cells) +
                      "; use a larger spacing, a smaller area (a cloud with stray far points has a "
                      "large bounding box), or raise max_cells");
  }
  const int nx = static_cast<int>(cellsX) + 1, ny = static_cast<int>(cellsY) + 1;
  const Eigen::Vector2d origin = area.min();
  const int cells = nx * ny;

  // Bin the points by nearest node (compressed rows: start[c] … start[c + 1]).
  std::vector<int> cellOf(static_cast<std::size_t>(cloud.cols()), -1);
  std::vector<int> start(static_cast<std::size_t>(cells) + 1, 0);
  GroundFitReport rep;
  rep.cells = cells;
  for (Eigen::Index k = 0; k < cloud.cols(); ++k) {
    const double fi = std::round((cloud(0, k) - origin.x()) / h);
    const double fj = std::round((cloud(1, k) - origin.y()) / h);
    if (fi < 0 || fj < 0 || fi >= nx || fj >= ny) continue;
    const int c = static_cast<int>(fj) * nx + static_cast<int>(fi);
    cellOf[static_cast<std::size_t>(k)] = c;
    ++start[static_cast<std::size_t>(c) + 1];
    ++rep.points_in_area;
  }
  for (int c = 0; c < cells; ++c) start[static_cast<std::size_t>(c) + 1] += start[c];
  std::vector<int> order(static_cast<std::size_t>(rep.points_in_area));
  {
    std::vector<int> fillPos(start.begin(), start.end() - 1);
    for (Eigen::Index k = 0; k < cloud.cols(); ++k) {
      const int c = cellOf[static_cast<std::size_t>(k)];
      if (c >= 0)
        order[static_cast<std::size_t>(fillPos[static_cast<std::size_t>(c)]++)] =
            static_cast<int>(k);
    }
  }
  // Sort each cell's points by height.
  for (int c = 0; c < cells; ++c) {
    std::sort(order.begin() + start[c], order.begin() + start[static_cast<std::size_t>(c) + 1],
              [&cloud](int a, int b) { return cloud(2, a) < cloud(2, b); });
  }

  // 1. Lowest supported height per cell.
  Eigen::MatrixXd low = Eigen::MatrixXd::Constant(ny, nx, kUnknown);
  for (int c = 0; c < cells; ++c) {
    const int b = start[static_cast<std::size_t>(c)], e = start[static_cast<std::size_t>(c) + 1];
    if (e - b < P.cluster_support) continue;
    int top = b;
    for (int k = b; k < e; ++k) {
      const double z0 = cloud(2, order[static_cast<std::size_t>(k)]);
      top = std::max(top, k);
      while (top < e && cloud(2, order[static_cast<std::size_t>(top)]) <= z0 + P.cluster_band) {
        ++top;
      }
      if (top - k >= P.cluster_support) {
        low(c / nx, c % nx) = z0;
        break;
      }
    }
  }
  // 2. Cells far below their neighbours are spikes and do not enter the opening.
  Eigen::MatrixXd base = low;
  {
    std::vector<double> nb;
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        if (std::isnan(low(j, i))) continue;
        nb.clear();
        for (int b = std::max(0, j - 1); b <= std::min(ny - 1, j + 1); ++b) {
          for (int a = std::max(0, i - 1); a <= std::min(nx - 1, i + 1); ++a) {
            if ((a != i || b != j) && !std::isnan(low(b, a))) nb.push_back(low(b, a));
          }
        }
        if (nb.size() >= 2 && low(j, i) < median(nb) - P.spike_depth) base(j, i) = kUnknown;
      }
    }
  }
  const int r = static_cast<int>(std::floor(P.opening_radius / h + 1e-9));
  const Eigen::MatrixXd E = r > 0 ? opening(base, r) : base;

  // 3. Ground points (gated per cell), then a robust quadratic fit per node over the ground
  //    points of its 3×3 block of cells.
  std::vector<char> ground(order.size(), 0);
  Eigen::MatrixXi ownGround = Eigen::MatrixXi::Zero(ny, nx);
  // The slope of E at a node by differences of its known neighbours (0 where there are none).
  auto slopeOfE = [&](int i, int j, int di, int dj) {
    const bool hasP = i + di < nx && j + dj < ny && !std::isnan(E(j + dj, i + di));
    const bool hasM = i - di >= 0 && j - dj >= 0 && !std::isnan(E(j - dj, i - di));
    if (hasP && hasM) return (E(j + dj, i + di) - E(j - dj, i - di)) / (2.0 * h);
    if (hasP) return (E(j + dj, i + di) - E(j, i)) / h;
    if (hasM) return (E(j, i) - E(j - dj, i - di)) / h;
    return 0.0;
  };
  for (int c = 0; c < cells; ++c) {
    const int j = c / nx, i = c % nx;
    const int b = start[static_cast<std::size_t>(c)], e = start[static_cast<std::size_t>(c) + 1];
    if (e == b || std::isnan(E(j, i))) continue;
    const double gx = slopeOfE(i, j, 1, 0), gy = slopeOfE(i, j, 0, 1);
    const Eigen::Vector2d node = origin + Eigen::Vector2d(i * h, j * h);
    for (int k = b; k < e; ++k) {
      const Eigen::Index pk = order[static_cast<std::size_t>(k)];
      const double R = E(j, i) + gx * (cloud(0, pk) - node.x()) + gy * (cloud(1, pk) - node.y());
      const double z = cloud(2, pk);
      if (z < R - P.cluster_band) {
        ++rep.rejected_below;
      } else if (z > R + P.ground_band) {
        ++rep.rejected_above;
      } else {
        ground[static_cast<std::size_t>(k)] = 1;
        ++ownGround(j, i);
      }
    }
  }
  ElevationGrid grid;
  grid.origin = origin;
  grid.dx = grid.dy = h;
  grid.heights = Eigen::MatrixXd::Zero(ny, nx);
  Eigen::MatrixXi measured = Eigen::MatrixXi::Zero(ny, nx);
  std::vector<Eigen::Vector3d> q, kept;
  std::vector<char> own, keptOwn;
  std::vector<double> res, scratch, absr;
  for (int c = 0; c < cells; ++c) {
    const int j = c / nx, i = c % nx;
    if (ownGround(j, i) < P.min_points) continue;
    const Eigen::Vector2d node = grid.node(i, j);
    q.clear();
    own.clear();
    for (int bj = std::max(0, j - 1); bj <= std::min(ny - 1, j + 1); ++bj) {
      for (int bi = std::max(0, i - 1); bi <= std::min(nx - 1, i + 1); ++bi) {
        const int cc = bj * nx + bi;
        // Only cells with enough ground evidence of their own contribute (a stray point in an
        // otherwise empty cell would be a high-leverage point of the fit).
        if (ownGround(bj, bi) < P.min_points) continue;
        for (int k = start[static_cast<std::size_t>(cc)];
             k < start[static_cast<std::size_t>(cc) + 1]; ++k) {
          if (!ground[static_cast<std::size_t>(k)]) continue;
          const Eigen::Index pk = order[static_cast<std::size_t>(k)];
          q.emplace_back((cloud(0, pk) - node.x()) / h, (cloud(1, pk) - node.y()) / h,
                         cloud(2, pk));
          own.push_back(cc == c);
        }
      }
    }
    double a = 0.0;
    bool converged = false;
    for (int iter = 0; iter < 8 && !converged; ++iter) {
      a = fitLocal(q, res, scratch);
      absr.resize(res.size());
      for (std::size_t k = 0; k < res.size(); ++k) absr[k] = std::abs(res[k]);
      const double limit = P.trim_sigma * std::max(1.4826 * median(absr), P.noise_floor);
      kept.clear();
      keptOwn.clear();
      for (std::size_t k = 0; k < q.size(); ++k) {
        if (std::abs(res[k]) <= limit) {
          kept.push_back(q[k]);
          keptOwn.push_back(own[k]);
        }
      }
      converged = kept.size() == q.size();
      q.swap(kept);
      own.swap(keptOwn);
    }
    if (!converged) a = fitLocal(q, res, scratch);  // the last trimmed set
    long long ownKept = 0;
    for (char o : own) ownKept += o;
    rep.trimmed += ownGround(j, i) - ownKept;
    if (ownKept < P.min_points) continue;
    grid.heights(j, i) = a;
    measured(j, i) = 1;
    rep.ground_points += ownKept;
    ++rep.measured_cells;
  }
  rep.coverage = static_cast<double>(rep.measured_cells) / cells;

  // 4. Holes.
  std::ostringstream where;
  where << "[" << area.min().x() << ", " << area.max().x() << "] x [" << area.min().y() << ", "
        << area.max().y() << "]";
  if (rep.measured_cells == 0) {
    throw DomainError("fitGround: no cell of the area " + where.str() + " has ground points (" +
                      std::to_string(rep.points_in_area) + " of the cloud's " +
                      std::to_string(cloud.cols()) + " points lie in it)");
  }
  if (rep.measured_cells < cells) {
    const Eigen::MatrixXd D2 = squaredDistanceToMeasured(measured);
    Eigen::Index mj = 0, mi = 0;
    const double d2 = D2.maxCoeff(&mj, &mi);
    rep.largest_hole_size = 2.0 * std::sqrt(d2) * h;
    rep.largest_hole_center = grid.node(static_cast<int>(mi), static_cast<int>(mj));
    rep.filled_cells = cells - rep.measured_cells;
    if (rep.largest_hole_size > P.max_hole_size) {
      std::ostringstream os;
      os.precision(3);
      os << "fitGround: the point cloud does not cover the area " << where.str() << ": "
         << 100.0 * rep.coverage << " % of its " << cells << " cells (spacing " << h
         << " m) have ground points; the largest hole, around (" << rep.largest_hole_center.x()
         << ", " << rep.largest_hole_center.y() << "), is " << rep.largest_hole_size
         << " m across (twice the distance to the nearest measured cell), more than max_hole_size"
         << " = " << P.max_hole_size << " m";
      throw DomainError(os.str());
    }
    fillHoles(grid.heights, measured);
  }
  // 5. Smoothing.
  for (int pass = 0; pass < P.smoothing_passes; ++pass) smooth(grid.heights);
  grid.validate("fitGround");
  return GroundFit{std::move(grid), std::move(measured), rep};
}

GroundFit fitGround(const PointCloud& cloud, const GroundFitParams& params) {
  try {
    return fitGroundImpl(cloud, params);
  } catch (const std::bad_alloc&) {
    throw ConfigError("fitGround: out of memory fitting " + std::to_string(cloud.cols()) +
                      " points (use a larger spacing or a smaller area, or lower max_cells)");
  }
}

std::shared_ptr<const GridSurface> fitGroundSurface(const PointCloud& cloud,
                                                    const GroundFitParams& params,
                                                    GroundFitReport* report,
                                                    const std::string& name) {
  GroundFit fit = fitGround(cloud, params);
  if (report) *report = fit.report;
  return std::make_shared<GridSurface>(std::move(fit.grid), params.end, name);
}

}  // namespace ommpc::surfaces
