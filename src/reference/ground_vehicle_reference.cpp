#include "ommpc/reference/ground_vehicle_reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "../util/text.hpp"
#include "ommpc/errors.hpp"

namespace ommpc::reference {
namespace {
using detail::formatNumber;

constexpr double kMaxNodes = 2e7;

}  // namespace

void GroundVehicleReference::Options::validate() const {
  const std::string who = "GroundVehicleReference::Options: ";
  if (!(std::isfinite(rampUpTime) && rampUpTime >= 0.0)) {
    throw ConfigError(who + "rampUpTime must be finite and >= 0, got " + formatNumber(rampUpTime));
  }
  if (loops < 1) throw ConfigError(who + "loops must be >= 1, got " + std::to_string(loops));
  if (!std::isfinite(startArcLength)) {
    throw ConfigError(who + "startArcLength must be finite, got " + formatNumber(startArcLength));
  }
  if (!(std::isfinite(tableDt) && tableDt > 0.0 && tableDt <= 1.0)) {
    throw ConfigError(who + "tableDt must be in (0, 1] s, got " + formatNumber(tableDt));
  }
  if (!(std::isfinite(domainCheckStep) && domainCheckStep > 0.0)) {
    throw ConfigError(who + "domainCheckStep must be positive and finite, got " +
                      formatNumber(domainCheckStep));
  }
}

GroundVehicleReference::GroundVehicleReference(Path2dPtr path, const models::GroundVehicle& model,
                                               double speed)
    : GroundVehicleReference(std::move(path), model, speed, Options{}) {}

GroundVehicleReference::GroundVehicleReference(Path2dPtr path, const models::GroundVehicle& model,
                                               double speed, const Options& options)
    : path_(std::move(path)), model_(model), speed_(speed), opt_(options) {
  if (!path_) throw ConfigError("GroundVehicleReference: the path is null");
  if (!(std::isfinite(speed_) && speed_ > 0.0)) {
    throw ConfigError("GroundVehicleReference: speed v_x^d must be positive and finite, got " +
                      formatNumber(speed_) + " m/s");
  }
  opt_.validate();
  const Path2d& P = *path_;
  const double L = P.length();
  if (P.closed()) {
    s0_ = P.normalize(opt_.startArcLength);
    sEnd_ = s0_ + opt_.loops * L;
  } else {
    if (opt_.loops != 1) {
      throw ConfigError("GroundVehicleReference: loops = " + std::to_string(opt_.loops) +
                        ", but path '" + P.name() + "' is open (it is driven once)");
    }
    if (!(opt_.startArcLength >= 0.0 && opt_.startArcLength < L)) {
      throw ConfigError("GroundVehicleReference: startArcLength " +
                        formatNumber(opt_.startArcLength) + " m is outside the open path '" +
                        P.name() + "' [0, " + formatNumber(L) + ")");
    }
    s0_ = opt_.startArcLength;
    sEnd_ = L;
  }

  // The driven part (one lap at most) against the domain, every domainCheckStep metres.
  const SurfaceFunction& F = model_.surface().function();
  const double span = std::min(sEnd_ - s0_, L);
  const double checks = std::ceil(span / opt_.domainCheckStep);
  if (!(checks <= kMaxNodes)) {
    throw ConfigError("GroundVehicleReference: domainCheckStep " +
                      formatNumber(opt_.domainCheckStep) + " m is too fine for a path of " +
                      formatNumber(span) + " m");
  }
  const int n = std::max(1, static_cast<int>(checks));
  double maxSlope = 0.0;  // max |hᵀd| along the path
  for (int i = 0; i <= n; ++i) {
    const double s = s0_ + span * i / n;
    const PathPoint pp = P.evaluate(s);
    const Eigen::Vector2d xy = pp.position;
    const bool inside = xy.allFinite() && F.contains(xy);
    if (!inside || !F.evaluate(xy).gradient.allFinite() || !std::isfinite(F.height(xy))) {
      const Eigen::AlignedBox2d box = F.domainBox();
      throw DomainError("GroundVehicleReference: path '" + P.name() +
                        "' at arc length s = " + formatNumber(P.normalize(s)) + " m, point (" +
                        formatNumber(xy.x()) + ", " + formatNumber(xy.y()) +
                        (inside ? "), has a non-finite height or gradient on surface '"
                                : "), is outside the domain of surface '") +
                        F.name() + "' (box [" + formatNumber(box.min().x()) + ", " +
                        formatNumber(box.max().x()) + "] x [" + formatNumber(box.min().y()) + ", " +
                        formatNumber(box.max().y()) + "])");
    }
    maxSlope = std::max(maxSlope, std::abs(F.evaluate(xy).gradient.dot(pp.tangent)));
  }

  // s(t) by RK4 until the end arc length is passed, then the last step solved for s = sEnd.
  // Steps of at most tableDt with a node at the end of the ramp (where the jerk of v jumps).
  dt_ = opt_.tableDt;
  if (opt_.rampUpTime > 0.0) dt_ = opt_.rampUpTime / std::ceil(opt_.rampUpTime / opt_.tableDt);
  // Node budget: twice the time at the slowest progress rate, plus the ramp.
  const double minRate = speed_ / std::sqrt(1.0 + maxSlope * maxSlope);
  const double expected = (opt_.rampUpTime + (sEnd_ - s0_) / minRate) / dt_;
  if (!(expected <= kMaxNodes)) {
    throw ConfigError("GroundVehicleReference: path '" + P.name() + "' (" +
                      formatNumber(sEnd_ - s0_) + " m at " + formatNumber(speed_) +
                      " m/s) needs about " + formatNumber(expected) + " table steps of " +
                      formatNumber(dt_) + " s (limit " + formatNumber(kMaxNodes) +
                      "): drive it fewer times (loops), faster (speed), or use a shorter path");
  }
  const double budget = 2.0 * expected + 16.0;
  nodes_.clear();
  nodes_.reserve(static_cast<std::size_t>(expected) + 4);
  nodes_.push_back(rates(0.0, s0_));
  double t = 0.0, s = s0_;
  while (true) {
    if (static_cast<double>(nodes_.size()) > budget) {
      throw ConfigError("GroundVehicleReference: s(t) does not reach the end of path '" + P.name() +
                        "' in " + formatNumber(budget) + " steps");
    }
    const double next = stepFrom(t, s, dt_, nodes_.back().sd);
    if (next >= sEnd_) break;
    s = next;
    t = dt_ * static_cast<double>(nodes_.size());
    nodes_.push_back(rates(t, s));
  }
  // Newton on h ↦ Φ(h) − sEnd in (0, dt], Φ the RK4 step from (t, s).
  double h = std::clamp((sEnd_ - s) / std::max(nodes_.back().sd, 1e-12), 0.0, dt_);
  for (int it = 0; it < 30; ++it) {
    const double phi = stepFrom(t, s, h, nodes_.back().sd);
    const double rate = std::max(sDot(t + h, phi), 1e-12);
    const double hn = std::clamp(h - (phi - sEnd_) / rate, 0.0, dt_);
    const bool done = std::abs(hn - h) <= 1e-15 * (1.0 + t);
    h = hn;
    if (done) break;
  }
  duration_ = t + h;
  nodes_.push_back(rates(duration_, sEnd_));
}

double GroundVehicleReference::ramp(double t) const {
  const double T = opt_.rampUpTime;
  if (!(T > 0.0) || t >= T) return speed_;
  const double x = std::max(t, 0.0) / T;
  return speed_ * x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

double GroundVehicleReference::rampRate(double t) const {
  const double T = opt_.rampUpTime;
  if (!(T > 0.0) || t >= T || t <= 0.0) return 0.0;
  const double x = t / T;
  return speed_ * 30.0 * x * x * (1.0 - x) * (1.0 - x) / T;
}

double GroundVehicleReference::speedAt(double t) const {
  if (!(t < duration_)) return 0.0;
  return ramp(t);
}

double GroundVehicleReference::sDot(double t, double s) const {
  const PathPoint p = path_->evaluate(s);
  const Eigen::Vector2d h = model_.surface().function().evaluate(p.position).gradient;
  const double hd = h.dot(p.tangent);
  return ramp(t) / std::sqrt(1.0 + hd * hd);
}

GroundVehicleReference::Node GroundVehicleReference::rates(double t, double s) const {
  const PathPoint p = path_->evaluate(s);
  const SurfaceLocal L = model_.surface().function().evaluate(p.position);
  const Eigen::Vector2d& d = p.tangent;
  const Eigen::Vector2d n(-d.y(), d.x());
  const double q = L.gradient.dot(d);  // hᵀd
  const double alpha = 1.0 / std::sqrt(1.0 + q * q);
  // d(hᵀd)/ds = dᵀ H d + κ hᵀn, dα/ds = −q α³ d(hᵀd)/ds
  const double dq = d.dot(L.hessian * d) + p.curvature * L.gradient.dot(n);
  const double dalpha = -q * alpha * alpha * alpha * dq;
  const double v = ramp(t);
  Node k;
  k.s = s;
  k.sd = alpha * v;
  k.sdd = dalpha * k.sd * v + alpha * rampRate(t);
  return k;
}

double GroundVehicleReference::stepFrom(double t, double s, double h, double k1) const {
  const double k2 = sDot(t + 0.5 * h, s + 0.5 * h * k1);
  const double k3 = sDot(t + 0.5 * h, s + 0.5 * h * k2);
  const double k4 = sDot(t + h, s + h * k3);
  return s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

void GroundVehicleReference::fill(double t, double s, bool moving, Full& f) const {
  const PathPoint p = path_->evaluate(s);
  const SurfaceLocal L = model_.surface().function().evaluate(p.position);
  const double hd = L.gradient.dot(p.tangent);
  f.t = t;
  f.s = s;
  f.alpha = 1.0 / std::sqrt(1.0 + hd * hd);
  f.beta = 1.0 / std::sqrt(1.0 + L.gradient.squaredNorm());
  f.speed = moving ? ramp(t) : 0.0;
  f.sDot = f.alpha * f.speed;
  f.heading = p.heading;
  f.curvature = p.curvature;
  f.tangent = p.tangent;
  f.position = Eigen::Vector3d(p.position.x(), p.position.y(), L.height);
  f.x = Point(SurfacePoint::fromPositionUnchecked(f.position),
              Angle::fromRadiansUnchecked(p.heading));
  f.u[0] = f.speed;
  f.u[1] = p.curvature * f.sDot / f.beta;
}

GroundVehicleReference::Full GroundVehicleReference::sampleFull(double t) const {
  Full f;
  if (!(t < duration_)) {  // the end (and NaN): hold, zero input
    fill(duration_, sEnd_, false, f);
    return f;
  }
  if (!(t > 0.0)) {
    fill(0.0, s0_, true, f);
    return f;
  }
  const std::size_t last = nodes_.size() - 2;  // the interval that ends at duration_
  const std::size_t k = std::min(last, static_cast<std::size_t>(t / dt_));
  const double tk = dt_ * static_cast<double>(k);
  const double H = k == last ? duration_ - tk : dt_;
  // Quintic Hermite interpolant of s on [t_k, t_k + H] from s, ṡ, s̈ at both ends.
  const Node& a = nodes_[k];
  const Node& b = nodes_[k + 1];
  const double x = std::clamp((t - tk) / H, 0.0, 1.0);
  const double E0 = b.s - a.s - H * a.sd - 0.5 * H * H * a.sdd;
  const double E1 = H * (b.sd - a.sd) - H * H * a.sdd;
  const double E2 = H * H * (b.sdd - a.sdd);
  const double c3 = 10.0 * E0 - 4.0 * E1 + 0.5 * E2;
  const double c4 = -15.0 * E0 + 7.0 * E1 - E2;
  const double c5 = 6.0 * E0 - 3.0 * E1 + 0.5 * E2;
  const double s = a.s + x * (H * a.sd + x * (0.5 * H * H * a.sdd + x * (c3 + x * (c4 + x * c5))));
  fill(t, std::clamp(s, a.s, b.s), true, f);
  return f;
}

void GroundVehicleReference::sample(double t, Point& x, Input& u) const {
  const Full f = sampleFull(t);
  x = f.x;
  u = f.u;
}

}  // namespace ommpc::reference
