#include "ommpc/reference/min_snap.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <string>
#include <utility>

#include "../util/text.hpp"
#include "ommpc/errors.hpp"

namespace ommpc::reference {
namespace {
using detail::formatNumber;

constexpr double kPi = std::numbers::pi;
constexpr int kPeakSamples = 200;    // per segment
constexpr int kHeadingSubKnots = 8;  // per segment, HeadingMode::Velocity

std::string wpName(std::size_t i) {
  return "waypoint " + std::to_string(i);
}

/// Rest-to-rest time over a distance L with a trapezoidal (or triangular) velocity profile.
double trapezoidTime(double L, double vmax, double amax) {
  if (L >= vmax * vmax / amax) return L / vmax + vmax / amax;
  return 2.0 * std::sqrt(L / amax);
}

std::vector<double> cumulative(const std::vector<double>& durations) {
  std::vector<double> t(durations.size() + 1, 0.0);
  for (std::size_t i = 0; i < durations.size(); ++i) t[i + 1] = t[i] + durations[i];
  return t;
}

/// Knots through the points at rest at both ends; heading row 0 fixed where given.
std::vector<SplineKnot> restKnots(const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<double>& times,
                                  const std::vector<double>* headings) {
  const std::size_t K = points.size();
  std::vector<SplineKnot> knots(K);
  for (std::size_t k = 0; k < K; ++k) {
    SplineKnot& kn = knots[k];
    kn.t = times[k];
    kn.value.block<1, 3>(0, 0) = points[k].transpose();
    kn.fixed.block<1, 3>(0, 0).setConstant(true);
    if (headings != nullptr) {
      kn.value(0, 3) = (*headings)[k];
      kn.fixed(0, 3) = true;
    } else {
      kn.fixed.col(3).setConstant(true);  // heading channel identically zero
    }
    if (k == 0 || k + 1 == K) kn.fixed.topRows<4>().setConstant(true);  // at rest (values 0)
  }
  return knots;
}

struct Peaks {
  double speed = 0.0;
  double acceleration = 0.0;
};

Peaks peaks(const PiecewisePolynomial& P) {
  Peaks pk;
  const std::vector<double>& b = P.breaks();
  for (int i = 0; i < P.segmentCount(); ++i) {
    const double T = b[i + 1] - b[i];
    for (int j = 0; j <= kPeakSamples; ++j) {
      const PiecewisePolynomial::Derivatives d = P.evaluateSegment(i, T * j / kPeakSamples);
      pk.speed = std::max(pk.speed, d.block<1, 3>(1, 0).norm());
      pk.acceleration = std::max(pk.acceleration, d.block<1, 3>(2, 0).norm());
    }
  }
  return pk;
}

/// ∂J/∂T_i at the optimum: the derivative of segment i's cost with its end derivatives held
/// (envelope theorem), by a central difference of the exact segment cost.
std::vector<double> costGradient(const PiecewisePolynomial& P) {
  const std::vector<double>& b = P.breaks();
  std::vector<double> g(P.segmentCount());
  for (int i = 0; i < P.segmentCount(); ++i) {
    const double T = b[i + 1] - b[i];
    const PiecewisePolynomial::Derivatives s = P.evaluateSegment(i, 0.0);
    const PiecewisePolynomial::Derivatives e = P.evaluateSegment(i, T);
    const double eps = 1e-5;
    const double Tp = T * (1.0 + eps), Tm = T * (1.0 - eps);
    const double cp = segmentSnapCost(hermiteSegment(s, e, Tp, 3), Tp);
    const double cm = segmentSnapCost(hermiteSegment(s, e, Tm, 3), Tm);
    g[i] = (cp - cm) / (Tp - Tm);
  }
  return g;
}

/// Projected gradient descent on J(T) with ΣT fixed (Mellinger & Kumar Sec. IV).
void refineTimes(const std::vector<Eigen::Vector3d>& points, std::vector<double>& T,
                 int iterations) {
  const std::size_t S = T.size();
  if (S < 2) return;
  PiecewisePolynomial P = minSnapThrough(points, cumulative(T));
  double J = snapCost(P);
  for (int it = 0; it < iterations; ++it) {
    std::vector<double> g = costGradient(P);
    const double mean = std::accumulate(g.begin(), g.end(), 0.0) / static_cast<double>(S);
    double rel = 0.0;
    for (std::size_t i = 0; i < S; ++i) {
      g[i] -= mean;
      rel = std::max(rel, std::abs(g[i]) / T[i]);
    }
    if (!(rel > 0.0) || !std::isfinite(rel)) return;
    double eta = 0.1 / rel;  // at most 10 % change of any segment time
    bool accepted = false;
    for (int halving = 0; halving < 8 && !accepted; ++halving, eta *= 0.5) {
      std::vector<double> Tn(S);
      for (std::size_t i = 0; i < S; ++i) Tn[i] = T[i] - eta * g[i];
      PiecewisePolynomial Pn = minSnapThrough(points, cumulative(Tn));
      const double Jn = snapCost(Pn);
      if (Jn < J) {
        accepted = true;
        const bool converged = J - Jn <= 1e-9 * J;
        T = std::move(Tn);
        P = std::move(Pn);
        J = Jn;
        if (converged) return;
      }
    }
    if (!accepted) return;
  }
}

PiecewisePolynomial withConstantHeading(const PiecewisePolynomial& P, double heading) {
  std::vector<PiecewisePolynomial::Coefficients> c(P.segmentCount());
  for (int i = 0; i < P.segmentCount(); ++i) {
    c[i] = P.coefficients(i);
    c[i].col(3).setZero();
    c[i](0, 3) = heading;
  }
  return PiecewisePolynomial(P.breaks(), std::move(c));
}

double unwrapNear(double raw, double previous) {
  return previous + std::remainder(raw - previous, 2.0 * kPi);
}

/// HeadingMode::Velocity: the position reproduced exactly on sub-knots (its derivatives 0..3
/// fixed there), the heading fixed to atan2(v_y, v_x) where the horizontal speed is high.
PiecewisePolynomial headingAlongVelocity(const PiecewisePolynomial& P, double fallback) {
  const std::vector<double>& b = P.breaks();
  std::vector<SplineKnot> knots;
  knots.reserve(static_cast<std::size_t>(P.segmentCount()) * kHeadingSubKnots + 1);
  for (int i = 0; i < P.segmentCount(); ++i) {
    const double T = b[i + 1] - b[i];
    for (int j = 0; j < kHeadingSubKnots; ++j) {
      SplineKnot kn;
      kn.t = j == 0 ? b[i] : b[i] + T * j / kHeadingSubKnots;
      kn.value = P.evaluateSegment(i, kn.t - b[i]);
      knots.push_back(kn);
    }
  }
  {
    SplineKnot kn;
    const int last = P.segmentCount() - 1;
    kn.t = b.back();
    kn.value = P.evaluateSegment(last, b.back() - b[last]);
    knots.push_back(kn);
  }
  double peak = 0.0;
  for (const SplineKnot& kn : knots) peak = std::max(peak, kn.value.block<1, 2>(1, 0).norm());
  if (peak < 1e-6) return withConstantHeading(P, fallback);
  const double threshold = 0.25 * peak;
  bool any = false;
  double previous = fallback;
  for (std::size_t k = 0; k < knots.size(); ++k) {
    SplineKnot& kn = knots[k];
    kn.fixed.block<4, 3>(0, 0).setConstant(true);
    const double vx = kn.value(1, 0), vy = kn.value(1, 1);
    kn.value.col(3).setZero();
    if (std::hypot(vx, vy) >= threshold) {
      const double psi = any ? unwrapNear(std::atan2(vy, vx), previous) : std::atan2(vy, vx);
      kn.value(0, 3) = psi;
      kn.fixed(0, 3) = true;
      previous = psi;
      any = true;
    }
    if (k == 0 || k + 1 == knots.size()) kn.fixed.block<3, 1>(1, 3).setConstant(true);
  }
  return solveMinSnapSpline(knots, 3);
}

}  // namespace

std::vector<Waypoint> defaultMinSnapWaypoints() {
  const double pts[7][3] = {{0.0, 0.0, 1.0},  {2.0, 0.5, 1.5},  {3.0, 2.5, 2.0}, {1.5, 4.0, 1.5},
                            {-0.5, 3.0, 2.5}, {-1.5, 1.0, 1.5}, {0.0, 0.0, 1.0}};
  std::vector<Waypoint> w(7);
  for (int i = 0; i < 7; ++i) w[i].p = Eigen::Vector3d(pts[i][0], pts[i][1], pts[i][2]);
  return w;
}

void MinSnapParams::validate() const {
  auto fail = [](const std::string& what) { throw ConfigError("MinSnapParams: " + what); };
  if (!(std::isfinite(maxSpeed) && maxSpeed > 0.0)) {
    fail("maxSpeed must be positive and finite, got " + formatNumber(maxSpeed));
  }
  if (!(std::isfinite(maxAcceleration) && maxAcceleration > 0.0)) {
    fail("maxAcceleration must be positive and finite, got " + formatNumber(maxAcceleration));
  }
  if (!(std::isfinite(duration) && duration >= 0.0)) {
    fail("duration must be >= 0 (0: from the limits), got " + formatNumber(duration));
  }
  if (timeRefinementIterations < 0 || timeRefinementIterations > 1000) {
    fail("timeRefinementIterations must lie in [0, 1000], got " +
         std::to_string(timeRefinementIterations));
  }
  if (!std::isfinite(heading)) fail("heading must be finite");
  if (name.empty()) fail("name must not be empty");
  const std::vector<Waypoint>& w = waypoints;
  if (w.empty()) return;  // the built-in course
  if (w.size() < 2) fail("need at least 2 waypoints, got " + std::to_string(w.size()));
  const bool timed = w.front().t.has_value();
  bool allHeadings = true;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (!w[i].p.allFinite()) fail(wpName(i) + ": position is not finite");
    if (w[i].heading && !std::isfinite(*w[i].heading)) fail(wpName(i) + ": heading is not finite");
    allHeadings = allHeadings && w[i].heading.has_value();
    if (w[i].t.has_value() != timed) {
      fail(wpName(i) + (timed ? " has no time" : " has a time") +
           ": either every waypoint has a time or none");
    }
    if (timed && !std::isfinite(*w[i].t)) fail(wpName(i) + ": time is not finite");
    if (i > 0 && timed && !(*w[i].t > *w[i - 1].t)) {
      fail(wpName(i) + ": time " + formatNumber(*w[i].t) +
           " is not after the previous waypoint's " + formatNumber(*w[i - 1].t));
    }
    if (i > 0 && !timed && (w[i].p - w[i - 1].p).norm() < 1e-9) {
      fail(wpName(i) + " coincides with " + wpName(i - 1) + " (give times to hover between them)");
    }
  }
  if (timed && duration > 0.0) fail("duration cannot be combined with waypoint times");
  if (headingMode == HeadingMode::Waypoints && !allHeadings) {
    fail("headingMode Waypoints needs a heading at every waypoint");
  }
}

PiecewisePolynomial minSnapThrough(const std::vector<Eigen::Vector3d>& points,
                                   const std::vector<double>& times) {
  if (points.size() < 2 || times.size() != points.size()) {
    throw ConfigError("minSnapThrough: need >= 2 points and one time per point, got " +
                      std::to_string(points.size()) + " points and " +
                      std::to_string(times.size()) + " times");
  }
  return solveMinSnapSpline(restKnots(points, times, nullptr), 3);
}

MinSnapTrajectory::MinSnapTrajectory(const MinSnapParams& params) : name_(params.name) {
  params.validate();
  waypoints_ = params.waypoints.empty() ? defaultMinSnapWaypoints() : params.waypoints;
  const std::size_t N = waypoints_.size();
  std::vector<Eigen::Vector3d> points(N);
  for (std::size_t i = 0; i < N; ++i) points[i] = waypoints_[i].p;

  if (waypoints_.front().t) {
    times_.resize(N);
    for (std::size_t i = 0; i < N; ++i) times_[i] = *waypoints_[i].t - *waypoints_.front().t;
  } else {
    std::vector<double> T(N - 1);
    for (std::size_t i = 0; i + 1 < N; ++i) {
      T[i] = trapezoidTime((points[i + 1] - points[i]).norm(), params.maxSpeed,
                           params.maxAcceleration);
    }
    refineTimes(points, T, params.timeRefinementIterations);
    const double total = std::accumulate(T.begin(), T.end(), 0.0);
    double alpha = 1.0;
    if (params.duration > 0.0) {
      alpha = params.duration / total;
    } else {
      const Peaks pk = peaks(minSnapThrough(points, cumulative(T)));
      alpha =
          std::max(pk.speed / params.maxSpeed, std::sqrt(pk.acceleration / params.maxAcceleration));
    }
    for (double& Ti : T) Ti *= alpha;
    times_ = cumulative(T);
    if (params.duration > 0.0) times_.back() = params.duration;
  }

  bool headings = true;
  for (const Waypoint& w : waypoints_) headings = headings && w.heading.has_value();
  HeadingMode mode = params.headingMode;
  if (mode == HeadingMode::Auto) mode = headings ? HeadingMode::Waypoints : HeadingMode::Constant;

  PiecewisePolynomial P;
  if (mode == HeadingMode::Waypoints) {
    std::vector<double> psi(N);
    for (std::size_t i = 0; i < N; ++i) {
      psi[i] = i == 0 ? *waypoints_[i].heading : unwrapNear(*waypoints_[i].heading, psi[i - 1]);
    }
    P = solveMinSnapSpline(restKnots(points, times_, &psi), 3);
  } else {
    P = minSnapThrough(points, times_);
    P = mode == HeadingMode::Velocity ? headingAlongVelocity(P, params.heading)
                                      : withConstantHeading(P, params.heading);
  }
  snapCost_ = reference::snapCost(P);
  const Peaks pk = peaks(P);
  peakSpeed_ = pk.speed;
  peakAcceleration_ = pk.acceleration;
  trajectory_ = std::make_shared<const PolynomialTrajectory>(name_, std::move(P));
}

TrajectoryPtr makeMinSnap(const MinSnapParams& params) {
  return std::make_shared<const MinSnapTrajectory>(params);
}

}  // namespace ommpc::reference
