#include "ommpc/reference/path2d.hpp"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

#include "../util/text.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/manifold/so2.hpp"

namespace ommpc::reference {
namespace {
using detail::formatNumber;

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kMaxSamplesPerSegment = 4096;
constexpr double kMaxNodeTurn = 0.25;  // rad between consecutive table nodes

// 5-point Gauss–Legendre on [0, 1].
constexpr double kGlX[5] = {0.5 - 0.5 * 0.9061798459386640, 0.5 - 0.5 * 0.5384693101056831, 0.5,
                            0.5 + 0.5 * 0.5384693101056831, 0.5 + 0.5 * 0.9061798459386640};
constexpr double kGlW[5] = {0.5 * 0.2369268850561891, 0.5 * 0.4786286704993665,
                            0.5 * 0.5688888888888889, 0.5 * 0.4786286704993665,
                            0.5 * 0.2369268850561891};

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Normalized quintic Hermite segment (x ∈ [0, 1], segment length h): coefficients from
// (P0, V0, A0, P1, V1, A1), V and A derivatives with respect to u = h x.
Eigen::Matrix<double, 6, 2> hermite(const Eigen::Vector2d& P0, const Eigen::Vector2d& V0,
                                    const Eigen::Vector2d& A0, const Eigen::Vector2d& P1,
                                    const Eigen::Vector2d& V1, const Eigen::Vector2d& A1,
                                    double h) {
  const Eigen::Vector2d E0 = P1 - P0 - h * V0 - 0.5 * h * h * A0;
  const Eigen::Vector2d E1 = h * (V1 - V0) - h * h * A0;
  const Eigen::Vector2d E2 = h * h * (A1 - A0);
  Eigen::Matrix<double, 6, 2> c;
  c.row(0) = P0.transpose();
  c.row(1) = (h * V0).transpose();
  c.row(2) = (0.5 * h * h * A0).transpose();
  c.row(3) = (10.0 * E0 - 4.0 * E1 + 0.5 * E2).transpose();
  c.row(4) = (-15.0 * E0 + 7.0 * E1 - E2).transpose();
  c.row(5) = (6.0 * E0 - 3.0 * E1 + 0.5 * E2).transpose();
  return c;
}

// Jerk and snap (derivatives 3 and 4 with respect to u) at both ends of a scalar Hermite
// segment, as linear functions of its data (P0, V0, A0, P1, V1, A1): rows j0, s0, j1, s1.
Eigen::Matrix<double, 4, 6> endJerkSnap(double h) {
  Eigen::Matrix<double, 4, 6> M;
  for (int k = 0; k < 6; ++k) {
    double d[6] = {0, 0, 0, 0, 0, 0};
    d[k] = 1.0;
    const double E0 = d[3] - d[0] - h * d[1] - 0.5 * h * h * d[2];
    const double E1 = h * (d[4] - d[1]) - h * h * d[2];
    const double E2 = h * h * (d[5] - d[2]);
    const double c3 = 10.0 * E0 - 4.0 * E1 + 0.5 * E2;
    const double c4 = -15.0 * E0 + 7.0 * E1 - E2;
    const double c5 = 6.0 * E0 - 3.0 * E1 + 0.5 * E2;
    const double h3 = h * h * h, h4 = h3 * h;
    M(0, k) = 6.0 * c3 / h3;
    M(1, k) = 24.0 * c4 / h4;
    M(2, k) = (6.0 * c3 + 24.0 * c4 + 60.0 * c5) / h3;
    M(3, k) = (24.0 * c4 + 120.0 * c5) / h4;
  }
  return M;
}

}  // namespace

void Path2d::Options::validate() const {
  if (samplesPerSegment < 2 || samplesPerSegment > kMaxSamplesPerSegment) {
    throw ConfigError("Path2d::Options: samplesPerSegment must be in [2, 4096], got " +
                      std::to_string(samplesPerSegment));
  }
}

Path2d::Path2d(std::vector<Eigen::Vector2d> waypoints, bool closed, std::string name)
    : Path2d(std::move(waypoints), closed, std::move(name), Options{}) {}

Path2d::Path2d(std::vector<Eigen::Vector2d> waypoints, bool closed, std::string name,
               const Options& options)
    : name_(std::move(name)), closed_(closed), opt_(options), waypoints_(std::move(waypoints)) {
  opt_.validate();
  const std::string who = "path '" + name_ + "': ";
  const int N = static_cast<int>(waypoints_.size());
  const int minimum = closed_ ? 3 : 2;
  if (N < minimum) {
    throw ConfigError(who + std::to_string(N) + " waypoint(s); " +
                      (closed_ ? "a closed" : "an open") + " path needs at least " +
                      std::to_string(minimum));
  }
  double scale = 1.0;
  for (int i = 0; i < N; ++i) {
    if (!waypoints_[i].allFinite()) {
      throw ConfigError(who + waypointLabel(i) + " is not finite (" +
                        formatNumber(waypoints_[i].x()) + ", " + formatNumber(waypoints_[i].y()) +
                        ")");
    }
    scale = std::max(scale, waypoints_[i].cwiseAbs().maxCoeff());
  }
  for (int i = 0; i + 1 < N + (closed_ ? 1 : 0); ++i) {
    const int j = (i + 1) % N;
    if ((waypoints_[j] - waypoints_[i]).norm() <= 1e-9 * scale) {
      throw ConfigError(who + waypointLabel(j) + " (" + formatNumber(waypoints_[j].x()) + ", " +
                        formatNumber(waypoints_[j].y()) + ") repeats " + waypointLabel(i) +
                        (j == 0 ? " (a closed path closes itself: do not repeat the first)" : ""));
    }
  }
  if (!closed_ && N == 2) {  // natural quintic needs 3 points: a straight line through the middle
    waypoints_.insert(waypoints_.begin() + 1, 0.5 * (waypoints_[0] + waypoints_[1]));
    midpointAdded_ = true;
  }
  solveSpline();
  int M = opt_.samplesPerSegment;
  while (true) {
    buildTable(M);
    double maxTurn = 0.0;
    int worst = 0;  // the segment of the sharpest turn between two nodes
    for (std::size_t j = 1; j < table_.size(); ++j) {
      const double turn = std::abs(table_[j].psi - table_[j - 1].psi);
      if (turn > maxTurn) {
        maxTurn = turn;
        worst =
            std::min(static_cast<int>((j - 1) / static_cast<std::size_t>(M)), segmentCount() - 1);
      }
    }
    if (maxTurn <= kMaxNodeTurn) break;
    if (M >= kMaxSamplesPerSegment) {
      throw ConfigError(who + "the spline turns too sharply " + segmentLabel(worst) +
                        " (a loop or near-cusp); add waypoints or smooth the corners");
    }
    M = std::min(2 * M, kMaxSamplesPerSegment);
    // The table is uniform (M nodes in every segment): bound its size, and the time to build
    // it, before growing it.
    if (static_cast<long long>(segmentCount()) * M + 1 > kMaxTableNodes) {
      throw ConfigError(who + "the spline turns too sharply " + segmentLabel(worst) +
                        " (one of its " + std::to_string(segmentCount()) +
                        " segments): its arc-length table would need more than " +
                        std::to_string(kMaxTableNodes) +
                        " nodes (Path2d::kMaxTableNodes); smooth the sharpest corners or add "
                        "waypoints around them");
    }
  }
}

void Path2d::solveSpline() {
  const int N = static_cast<int>(waypoints_.size());
  const int S = closed_ ? N : N - 1;
  segments_.assign(S, Segment{});
  double u = 0.0, hsum = 0.0;
  for (int i = 0; i < S; ++i) {
    Segment& g = segments_[i];
    g.h = (waypoints_[(i + 1) % N] - waypoints_[i]).norm();
    g.u0 = u;
    u += g.h;
    hsum += g.h;
  }
  const double hm = hsum / S;  // scale: unknowns V (dimensionless) and A·hm
  // Unknowns 2k: V_k, 2k + 1: A_k hm. Rows: two per junction (jerk·hm³, snap·hm⁴).
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(2 * N, 2);
  int row = 0;
  // Adds w × (end quantities q of segment i) to `row`; q: 0 j0, 1 s0, 2 j1, 3 s1.
  auto add = [&](int r, int i, int q, double w) {
    const Eigen::Matrix<double, 4, 6> E = endJerkSnap(segments_[i].h);
    const int a = i, b = (i + 1) % N;
    const double sc = (q % 2 == 0) ? hm * hm * hm : hm * hm * hm * hm;
    rhs.row(r) -= w * sc * (E(q, 0) * waypoints_[a] + E(q, 3) * waypoints_[b]).transpose();
    trip.emplace_back(r, 2 * a, w * sc * E(q, 1));
    trip.emplace_back(r, 2 * a + 1, w * sc * E(q, 2) / hm);
    trip.emplace_back(r, 2 * b, w * sc * E(q, 4));
    trip.emplace_back(r, 2 * b + 1, w * sc * E(q, 5) / hm);
  };
  for (int k = 0; k < N; ++k) {
    const bool interior = closed_ || (k > 0 && k < N - 1);
    if (interior) {
      const int L = (k + S - 1) % S, R = k % S;
      add(row, L, 2, 1.0);
      add(row, R, 0, -1.0);
      ++row;
      add(row, L, 3, 1.0);
      add(row, R, 1, -1.0);
      ++row;
    } else {
      const int i = k == 0 ? 0 : S - 1;
      add(row++, i, k == 0 ? 0 : 2, 1.0);
      add(row++, i, k == 0 ? 1 : 3, 1.0);
    }
  }
  Eigen::SparseMatrix<double> A(2 * N, 2 * N);
  A.setFromTriplets(trip.begin(), trip.end());
  A.makeCompressed();
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success) {
    throw ConfigError("path '" + name_ +
                      "': no spline through these waypoints can be computed in double precision "
                      "(consecutive waypoints are too close together or too unevenly spaced)");
  }
  const Eigen::MatrixXd sol = lu.solve(rhs);
  if (lu.info() != Eigen::Success || !sol.allFinite()) {
    throw ConfigError("path '" + name_ +
                      "': no finite spline through these waypoints (consecutive waypoints are too "
                      "close together or too unevenly spaced)");
  }
  for (int i = 0; i < S; ++i) {
    const int a = i, b = (i + 1) % N;
    const Eigen::Vector2d Va = sol.row(2 * a).transpose(), Vb = sol.row(2 * b).transpose();
    const Eigen::Vector2d Aa = sol.row(2 * a + 1).transpose() / hm;
    const Eigen::Vector2d Ab = sol.row(2 * b + 1).transpose() / hm;
    segments_[i].c = hermite(waypoints_[a], Va, Aa, waypoints_[b], Vb, Ab, segments_[i].h);
  }
}

void Path2d::derivativesX(int segment, double x, Eigen::Vector2d& d1, Eigen::Vector2d* d2,
                          Eigen::Vector2d* d3) const {
  const Eigen::Matrix<double, 6, 2>& c = segments_[segment].c;
  // Horner for c' = Σ k c_k x^{k−1}, c'' and c'''.
  d1 = 5.0 * c.row(5).transpose();
  for (int k = 4; k >= 1; --k) d1 = d1 * x + double(k) * c.row(k).transpose();
  if (d2) {
    Eigen::Vector2d v = 20.0 * c.row(5).transpose();
    v = v * x + 12.0 * c.row(4).transpose();
    v = v * x + 6.0 * c.row(3).transpose();
    v = v * x + 2.0 * c.row(2).transpose();
    *d2 = v;
  }
  if (d3) {
    Eigen::Vector2d v = 60.0 * c.row(5).transpose();
    v = v * x + 24.0 * c.row(4).transpose();
    v = v * x + 6.0 * c.row(3).transpose();
    *d3 = v;
  }
}

double Path2d::speedX(int segment, double x) const {
  Eigen::Vector2d d1;
  derivativesX(segment, x, d1, nullptr, nullptr);
  return d1.norm();
}

double Path2d::arcX(int segment, double x0, double x1) const {
  const double w = x1 - x0;
  double sum = 0.0;
  for (int q = 0; q < 5; ++q) sum += kGlW[q] * speedX(segment, x0 + w * kGlX[q]);
  return sum * w;
}

std::string Path2d::waypointLabel(int i) const {
  const int n = static_cast<int>(waypoints_.size());
  i = ((i % n) + n) % n;
  if (midpointAdded_) {
    if (i == 1) return "the midpoint of " + waypointLabel(0) + " and " + waypointLabel(2);
    if (i == 2) i = 1;
  }
  const int original = n - (midpointAdded_ ? 1 : 0);
  const auto& lines = opt_.sourceLines;
  if (static_cast<int>(lines.size()) == original) return "line " + std::to_string(lines[i]);
  return "waypoint " + std::to_string(i);
}

std::string Path2d::segmentLabel(int i) const {
  return "between " + waypointLabel(i) + " and " + waypointLabel(i + 1);
}

void Path2d::buildTable(int perSegment) {
  perSegment_ = perSegment;
  const int S = segmentCount();
  const int N = static_cast<int>(waypoints_.size());
  const std::size_t nodes = static_cast<std::size_t>(S) * perSegment + 1;
  table_.assign(nodes, Node{});
  knotS_.assign(closed_ ? N + 1 : N, 0.0);
  const double dx = 1.0 / perSegment;
  box_ = Eigen::AlignedBox2d();
  double sag = 0.0;
  // Node j: segment j / M at x = (j mod M) / M; the last node is the end of the last segment.
  for (std::size_t j = 0; j < nodes; ++j) {
    const int seg = j + 1 == nodes ? S - 1 : static_cast<int>(j / perSegment);
    const double x = j + 1 == nodes ? 1.0 : double(j % perSegment) * dx;
    const double h = segments_[seg].h;
    Eigen::Vector2d d1;
    derivativesX(seg, x, d1, nullptr, nullptr);
    if (!(d1.norm() / h > 1e-3)) {
      throw ConfigError("path '" + name_ + "': the spline has a cusp (zero speed) " +
                        segmentLabel(seg) + "; add or move waypoints");
    }
    const double a = std::atan2(d1.y(), d1.x());
    table_[j].du = d1.norm() / h;
    if (j == 0) {
      table_[j].s = 0.0;
      table_[j].psi = a;
    } else {
      // The interval from node j − 1 to node j.
      const int ps = static_cast<int>((j - 1) / perSegment);
      const double px = double((j - 1) % perSegment) * dx;
      for (int q = 0; q < 5; ++q) {
        const double sp = speedX(ps, px + dx * kGlX[q]) / segments_[ps].h;
        if (!(sp > 1e-3)) {
          throw ConfigError("path '" + name_ + "': the spline has a cusp (zero speed) " +
                            segmentLabel(ps) + "; add or move waypoints");
        }
      }
      const double ds = arcX(ps, px, px + dx);
      table_[j].s = table_[j - 1].s + ds;
      table_[j].psi = table_[j - 1].psi + wrapAngle(a - table_[j - 1].psi);
      sag = std::max(sag, ds * std::abs(table_[j].psi - table_[j - 1].psi) / 4.0);
    }
    if (j % perSegment == 0 && j + 1 < nodes) knotS_[j / perSegment] = table_[j].s;
    const Eigen::Matrix<double, 6, 2>& c = segments_[seg].c;
    Eigen::Vector2d p = c.row(5).transpose();
    for (int k = 4; k >= 0; --k) p = p * x + c.row(k).transpose();
    box_.extend(p);
  }
  length_ = table_.back().s;
  knotS_.back() = length_;
  if (closed_) {
    turning_ = kTwoPi * std::round((table_.back().psi - table_.front().psi) / kTwoPi);
    table_.back().psi = table_.front().psi + turning_;
  } else {
    turning_ = table_.back().psi - table_.front().psi;
  }
  for (const Eigen::Vector2d& w : waypoints_) box_.extend(w);
  box_.min().array() -= sag;
  box_.max().array() += sag;
}

double Path2d::normalize(double s) const {
  if (!std::isfinite(s)) return 0.0;
  if (!closed_) return std::clamp(s, 0.0, length_);
  double r = std::fmod(s, length_);
  if (r < 0.0) r += length_;
  if (r >= length_) r = 0.0;
  return r;
}

PathPoint Path2d::pointAt(int segment, double x, double s, double psiNear) const {
  Eigen::Vector2d d1, d2, d3;
  derivativesX(segment, x, d1, &d2, &d3);
  const Eigen::Matrix<double, 6, 2>& c = segments_[segment].c;
  Eigen::Vector2d p = c.row(5).transpose();
  for (int k = 4; k >= 0; --k) p = p * x + c.row(k).transpose();
  const double sp = d1.norm();
  const double sp3 = sp * sp * sp;
  const double cr = cross2(d1, d2);
  PathPoint out;
  out.s = s;
  out.position = p;
  out.tangent = d1 / sp;
  out.heading = psiNear + wrapAngle(std::atan2(d1.y(), d1.x()) - psiNear);
  out.curvature = cr / sp3;
  const double dkdx = cross2(d1, d3) / sp3 - 3.0 * cr * d1.dot(d2) / (sp3 * sp * sp);
  out.curvatureRate = dkdx / sp;
  return out;
}

namespace {
// Index j of the table node with s_j ≤ s < s_{j+1} (clamped to the last interval).
template <class Table>
std::size_t findNode(const Table& table, double s) {
  std::size_t lo = 0, hi = table.size() - 1;  // table[lo].s ≤ s < table[hi].s
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (table[mid].s <= s) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}
}  // namespace

double Path2d::locate(double sn, std::size_t& node, int& segment) const {
  const std::size_t j = findNode(table_, sn);
  const int seg = static_cast<int>(j / perSegment_);
  const double x0 = double(j % perSegment_) / perSegment_, x1 = x0 + 1.0 / perSegment_;
  const double target = sn - table_[j].s;
  const double span = table_[j + 1].s - table_[j].s;
  const double h = segments_[seg].h;
  // Initial guess: the cubic Hermite interpolant of x(s) with dx/ds = 1/(h |dp/du|) at the nodes.
  const double r = std::clamp(target / span, 0.0, 1.0);
  const double m0 = span / (h * table_[j].du), m1 = span / (h * table_[j + 1].du);
  double x = x0 + (x1 - x0) * r * r * (3.0 - 2.0 * r) + r * (1.0 - r) * ((1.0 - r) * m0 - r * m1);
  x = std::clamp(x, x0, x1);
  // Newton on s(x) − s: s(x) by quadrature from the node, ds/dx = |dc/dx|. Converges
  // quadratically: once the residual is below 1e-9 m, the error after the step is at rounding
  // level (the guess is usually that close already: one or two iterations).
  for (int it = 0; it < 12; ++it) {
    const double F = arcX(seg, x0, x) - target;
    const double sp = speedX(seg, x);
    x = std::clamp(x - F / sp, x0, x1);
    if (std::abs(F) <= 1e-9) break;
  }
  node = j;
  segment = seg;
  return x;
}

double Path2d::parameterAt(double s, int* segment) const {
  std::size_t j = 0;
  int seg = 0;
  const double x = locate(normalize(s), j, seg);
  if (segment) *segment = seg;
  return segments_[seg].u0 + x * segments_[seg].h;
}

PathPoint Path2d::evaluate(double s) const {
  const double sn = normalize(s);
  const double laps = closed_ && std::isfinite(s) ? std::round((s - sn) / length_) : 0.0;
  std::size_t j = 0;
  int seg = 0;
  const double x = locate(sn, j, seg);
  return pointAt(seg, x, sn, table_[j].psi + laps * turning_);
}

Eigen::Matrix<double, 6, 2> Path2d::segmentDerivatives(int segment, double tau) const {
  const Segment& g = segments_[segment];
  const double x = tau / g.h;
  Eigen::Matrix<double, 6, 2> out = Eigen::Matrix<double, 6, 2>::Zero();
  // Derivative r of Σ c_k x^k with respect to x, then divided by h^r.
  double hr = 1.0;
  for (int r = 0; r <= 5; ++r) {
    Eigen::Vector2d v = Eigen::Vector2d::Zero();
    for (int k = 5; k >= r; --k) {
      double f = 1.0;
      for (int q = 0; q < r; ++q) f *= double(k - q);
      v = v * x + f * g.c.row(k).transpose();
    }
    out.row(r) = (v / hr).transpose();
    hr *= g.h;
  }
  return out;
}

}  // namespace ommpc::reference
