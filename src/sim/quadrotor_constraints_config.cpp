#include "ommpc/sim/quadrotor_constraints_config.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"

namespace ommpc::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A flat list of groups of `width` numbers (x, y, r, x, y, r, ...), each radius positive.
template <int W>
void readGroups(const config::Reader& s, const std::string& key,
                std::vector<Eigen::Matrix<double, W, 1>>& out) {
  Eigen::VectorXd flat;
  if (!s.getVector(key, flat, -1, -1e6, 1e6)) return;
  if (flat.size() % W != 0)
    s.fail(key, "needs groups of " + std::to_string(W) + " numbers (" +
                    (W == 3 ? std::string("x, y, radius") : std::string("x, y, z, radius")) +
                    "), got " + std::to_string(flat.size()));
  out.clear();
  for (int i = 0; i + W <= flat.size(); i += W) {
    const Eigen::Matrix<double, W, 1> g = flat.segment<W>(i);
    if (!(g[W - 1] > 0.0))
      s.fail(key, "radius of entry " + std::to_string(i / W + 1) + " must be positive");
    out.push_back(g);
  }
}

template <int W>
Eigen::VectorXd flatten(const std::vector<Eigen::Matrix<double, W, 1>>& groups) {
  Eigen::VectorXd flat(W * static_cast<int>(groups.size()));
  for (std::size_t i = 0; i < groups.size(); ++i)
    flat.segment<W>(W * static_cast<int>(i)) = groups[i];
  return flat;
}

}  // namespace

bool QuadrotorConstraintConfig::anyState() const {
  return tiltMaxDeg > 0.0 || speedMax > 0.0 || hasFloor || hasGeofence || !cylinders.empty() ||
         !spheres.empty();
}

Eigen::Vector4d QuadrotorConstraintConfig::rateLimit() const {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const double w = bodyRateRateMax > 0.0 ? bodyRateRateMax : inf;
  return Eigen::Vector4d(thrustRateMax > 0.0 ? thrustRateMax : inf, w, w, w);
}

void QuadrotorConstraintConfig::validate() const {
  const std::string at = "mpc.constraints.";
  if (!(tiltMaxDeg >= 0.0 && tiltMaxDeg < 90.0))
    throw ConfigError(at + "tilt_max must lie in [0, 90) deg (0: none)");
  if (!(speedMax >= 0.0)) throw ConfigError(at + "speed_max must be >= 0 (0: none)");
  if (hasGeofence && !(geofenceMin.array() < geofenceMax.array()).all())
    throw ConfigError(at + "geofence_min must lie below geofence_max on every axis");
  if (hasFloor && hasGeofence && !(floor < geofenceMax.z()))
    throw ConfigError(
        at + "floor = " + config::Writer::formatDouble(floor) +
        " must lie below geofence_max z = " + config::Writer::formatDouble(geofenceMax.z()) +
        " (no altitude would satisfy both)");
  for (const auto& c : cylinders)
    if (!(c[2] > 0.0)) throw ConfigError(at + "cylinders: every radius must be positive");
  for (const auto& c : spheres)
    if (!(c[3] > 0.0)) throw ConfigError(at + "spheres: every radius must be positive");
  if (!(margin >= 0.0)) throw ConfigError(at + "margin must be >= 0");
  if (!(softWeight >= 0.0 && std::isfinite(softWeight)))
    throw ConfigError(at + "soft_weight must be finite and >= 0 (0: hard)");
  if (!(thrustRateMax >= 0.0 && bodyRateRateMax >= 0.0))
    throw ConfigError(at + "thrust_rate_max and body_rate_rate_max must be >= 0 (0: none)");
}

void QuadrotorConstraintConfig::read(const config::Reader& s) {
  if (s.has("linearize"))
    s.fail("linearize",
           "has moved to mpc.linearize (it chooses the linearization of the dynamics "
           "and the cost too)");
  s.get("tilt_max", tiltMaxDeg, 0.0, 89.9);
  s.get("speed_max", speedMax, 0.0, 1000.0);
  if (s.get("floor", floor, -1e6, 1e6)) hasFloor = true;
  const bool lo = s.get("geofence_min", geofenceMin, -1e6, 1e6);
  const bool hi = s.get("geofence_max", geofenceMax, -1e6, 1e6);
  if (lo != hi) s.fail(lo ? "geofence_min" : "geofence_max", "needs geofence_min and geofence_max");
  hasGeofence = lo && hi;
  if (hasGeofence && !(geofenceMin.array() < geofenceMax.array()).all())
    s.fail("geofence_max", "must lie above geofence_min on every axis");
  readGroups<3>(s, "cylinders", cylinders);
  readGroups<4>(s, "spheres", spheres);
  s.get("margin", margin, 0.0, 100.0);
  s.get("soft_weight", softWeight, 0.0, 1e12);
  s.get("thrust_rate_max", thrustRateMax, 0.0, 1e6);
  s.get("body_rate_rate_max", bodyRateRateMax, 0.0, 1e6);
  s.finish();
  validate();
}

void QuadrotorConstraintConfig::write(config::Writer& w) const {
  w.set("tilt_max", tiltMaxDeg);
  w.set("speed_max", speedMax);
  if (hasFloor) w.set("floor", floor);
  if (hasGeofence) {
    w.set("geofence_min", geofenceMin);
    w.set("geofence_max", geofenceMax);
  }
  if (!cylinders.empty()) w.set("cylinders", flatten<3>(cylinders));
  if (!spheres.empty()) w.set("spheres", flatten<4>(spheres));
  w.set("margin", margin);
  w.set("soft_weight", softWeight);
  w.set("thrust_rate_max", thrustRateMax);
  w.set("body_rate_rate_max", bodyRateRateMax);
}

template <System S>
std::vector<StageConstraintPtr<S>> QuadrotorConstraintConfig::build() const {
  validate();
  constexpr double inf = std::numeric_limits<double>::infinity();
  const models::QuadrotorFrame frame{};  // ENU world, FLU body: up = +z, thrust along +z_body
  std::vector<std::shared_ptr<StageConstraint<S>>> out;
  if (tiltMaxDeg > 0.0)
    out.push_back(std::make_shared<models::TiltConstraint<S>>(tiltMaxDeg * kDeg, frame));
  if (speedMax > 0.0) out.push_back(std::make_shared<models::SpeedConstraint<S>>(speedMax));
  if (hasFloor || hasGeofence) {
    Eigen::Vector3d lo = hasGeofence ? geofenceMin : Eigen::Vector3d::Constant(-inf);
    const Eigen::Vector3d hi = hasGeofence ? geofenceMax : Eigen::Vector3d::Constant(inf);
    if (hasFloor) lo.z() = std::max(lo.z(), floor);
    out.push_back(std::make_shared<models::BoxGeofence<S>>(lo, hi));
  }
  for (std::size_t i = 0; i < cylinders.size(); ++i) {
    const auto& c = cylinders[i];
    out.push_back(std::make_shared<models::KeepOutConstraint<S>>(
        Eigen::Vector3d(c[0], c[1], 0.0), c[2] + margin, true, frame,
        "cylinder " + std::to_string(i + 1)));
  }
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const auto& c = spheres[i];
    out.push_back(std::make_shared<models::KeepOutConstraint<S>>(
        c.head<3>(), c[3] + margin, false, frame, "sphere " + std::to_string(i + 1)));
  }
  for (auto& c : out) c->l1 = softWeight;
  return {out.begin(), out.end()};
}

template std::vector<StageConstraintPtr<models::Quadrotor>>
QuadrotorConstraintConfig::build<models::Quadrotor>() const;
template std::vector<StageConstraintPtr<models::QuadrotorRateLoop>>
QuadrotorConstraintConfig::build<models::QuadrotorRateLoop>() const;

ConstraintMargins constraintMargins(const QuadrotorConstraintConfig& c, const Eigen::Vector3d& p,
                                    const Eigen::Vector3d& v, const Eigen::Matrix3d& R) {
  ConstraintMargins m;
  m.tiltDeg = std::acos(std::clamp(R(2, 2), -1.0, 1.0)) / kDeg;
  m.speed = v.norm();
  for (const auto& cyl : c.cylinders)
    m.clearance = std::min(m.clearance, (p.head<2>() - cyl.head<2>()).norm() - cyl[2]);
  for (const auto& sph : c.spheres)
    m.clearance = std::min(m.clearance, (p - sph.head<3>()).norm() - sph[3]);
  if (c.hasFloor) m.floorMargin = p.z() - c.floor;
  if (c.hasGeofence)
    m.geofenceExcess = (p - p.cwiseMax(c.geofenceMin).cwiseMin(c.geofenceMax)).norm();
  return m;
}

}  // namespace ommpc::sim
