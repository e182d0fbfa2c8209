#include "ommpc/sim/quadrotor_constraints_config.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <type_traits>

#include "ommpc/config/reader.hpp"
#include "ommpc/config/schema.hpp"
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
         !spheres.empty() || motorThrust;
}

Eigen::Vector4d QuadrotorConstraintConfig::rateLimit() const {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const double w = bodyRateRateMax > 0.0 ? bodyRateRateMax : inf;
  return Eigen::Vector4d(thrustRateMax > 0.0 ? thrustRateMax : inf, w, w, w);
}

const config::Schema<QuadrotorConstraintConfig>& quadrotorConstraintSchema() {
  using Q = QuadrotorConstraintConfig;
  using Custom = config::Field<Q>::Custom;
  // floor, the geofence and the obstacles are hand-written: they are optional (absent: none,
  // and then not written back), the geofence takes both corners or none, and the obstacles are
  // flat lists of groups of 3 or 4 numbers.
  const Custom floorKey{
      [](const config::Reader& s, const std::string& k, Q& c) {
        if (s.get(k, c.floor, -1e6, 1e6)) c.hasFloor = true;
      },
      [](config::Writer& w, const std::string& k, const Q& c) {
        if (c.hasFloor) w.set(k, c.floor);
      },
      [](const Q& c) { return c.hasFloor ? config::Writer::formatDouble(c.floor) : "none"; },
      "[-1.0e+06, 1.0e+06]"};
  // geofence_min reads both corners (they are checked together); geofence_max only writes.
  const Custom fenceMin{
      [](const config::Reader& s, const std::string&, Q& c) {
        const bool lo = s.get("geofence_min", c.geofenceMin, -1e6, 1e6);
        const bool hi = s.get("geofence_max", c.geofenceMax, -1e6, 1e6);
        if (lo != hi)
          s.fail(lo ? "geofence_min" : "geofence_max", "needs geofence_min and geofence_max");
        c.hasGeofence = lo && hi;
        if (c.hasGeofence && !(c.geofenceMin.array() < c.geofenceMax.array()).all())
          s.fail("geofence_max", "must lie above geofence_min on every axis");
      },
      [](config::Writer& w, const std::string& k, const Q& c) {
        if (c.hasGeofence) w.set(k, c.geofenceMin);
      },
      [](const Q& c) { return c.hasGeofence ? config::formatVector(c.geofenceMin) : "none"; },
      "3 x [-1.0e+06, 1.0e+06]"};
  const Custom fenceMax{
      [](const config::Reader&, const std::string&, Q&) {},
      [](config::Writer& w, const std::string& k, const Q& c) {
        if (c.hasGeofence) w.set(k, c.geofenceMax);
      },
      [](const Q& c) { return c.hasGeofence ? config::formatVector(c.geofenceMax) : "none"; },
      "3 x [-1.0e+06, 1.0e+06]"};
  const Custom cylinderKey{
      [](const config::Reader& s, const std::string& k, Q& c) { readGroups<3>(s, k, c.cylinders); },
      [](config::Writer& w, const std::string& k, const Q& c) {
        if (!c.cylinders.empty()) w.set(k, flatten<3>(c.cylinders));
      },
      [](const Q& c) {
        return c.cylinders.empty() ? "none" : config::formatVector(flatten<3>(c.cylinders));
      },
      "x, y, radius, ..."};
  const Custom sphereKey{
      [](const config::Reader& s, const std::string& k, Q& c) { readGroups<4>(s, k, c.spheres); },
      [](config::Writer& w, const std::string& k, const Q& c) {
        if (!c.spheres.empty()) w.set(k, flatten<4>(c.spheres));
      },
      [](const Q& c) {
        return c.spheres.empty() ? "none" : config::formatVector(flatten<4>(c.spheres));
      },
      "x, y, z, radius, ..."};
  static const config::Schema<Q> schema = [&] {
    config::Schema<Q> s{
        {"", "tilt_max", &Q::tiltMaxDeg, 0.0, 89.9, "thrust axis from up, deg (0: none)"},
        {"", "speed_max", &Q::speedMax, 0.0, 1000.0, "|v|, m/s (0: none)"},
        {"", "floor", floorKey, "lowest altitude z, m (absent: none)"},
        {"", "geofence_min", fenceMin, "box corner, m (with geofence_max; absent: none)"},
        {"", "geofence_max", fenceMax, "box corner, m (with geofence_min)"},
        {"", "cylinders", cylinderKey, "vertical keep-out cylinders, m"},
        {"", "spheres", sphereKey, "keep-out spheres, m"},
        {"", "margin", &Q::margin, 0.0, 100.0, "added to every keep-out radius in the MPC, m"},
        {"", "soft_weight", &Q::softWeight, 0.0, 1e12, "L1 weight per row and stage (0: hard)"},
        {"", "thrust_rate_max", &Q::thrustRateMax, 0.0, 1e6, "|d a_T/dt|, m/s^3 (0: none)"},
        {"", "body_rate_rate_max", &Q::bodyRateRateMax, 0.0, 1e6,
         "|dw/dt| per axis, rad/s^2 (0: none)"},
        {"", "motor_thrust", &Q::motorThrust,
         "motor thrusts inside [motor.thrust_min, motor.thrust_max] (rate-loop model)"},
    };
    using M = models::MotorThrustParams;
    s.nest("motor", &Q::motor,
           config::Schema<M>{
               {"", "thrust_min", &M::thrustMin, 0.0, 1e4, "per motor, N"},
               {"", "thrust_max", &M::thrustMax, 1e-3, 1e4, "per motor, N"},
               {"", "arm_length", &M::armLength, 1e-3, 10.0, "centre to motor axis, m"},
               {"", "mass", &M::mass, 0.05, 100.0, "kg"},
               {"", "inertia", &M::inertia, 1e-7, 100.0, "J_xx, J_yy, J_zz, kg m^2"},
               {"", "torque_gain", &M::torqueGain, 1e-3, 100.0,
                "k in the torque k J T_w^-1 (w_c - w)"},
               {"", "gyroscopic", &M::gyroscopic, "add w x J w to the torque"},
               {"", "margin", &M::margin, 0.0, 1e3, "N off both ends of the thrust range"},
           });
    return s;
  }();
  return schema;
}

void QuadrotorConstraintConfig::validate() const {
  const std::string at = "mpc.constraints.";
  quadrotorConstraintSchema().validate(*this, "QuadrotorConstraintConfig", at);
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
  if (!(motor.thrustMin + 2.0 * motor.margin < motor.thrustMax))
    throw ConfigError(
        at + "motor: thrust_min + 2 margin = " +
        config::Writer::formatDouble(motor.thrustMin + 2.0 * motor.margin) +
        " N must lie below thrust_max = " + config::Writer::formatDouble(motor.thrustMax) + " N");
}

void QuadrotorConstraintConfig::read(const config::Reader& s) {
  if (s.has("linearize"))
    s.fail("linearize",
           "has moved to mpc.linearize (it chooses the linearization of the dynamics "
           "and the cost too)");
  quadrotorConstraintSchema().read(s, *this);
  s.finish();
  validate();
}

void QuadrotorConstraintConfig::write(config::Writer& w) const {
  quadrotorConstraintSchema().write(w, *this);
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
  if (motorThrust) {
    if constexpr (std::is_same_v<S, models::QuadrotorRateLoop>)
      out.push_back(std::make_shared<models::MotorThrustConstraint<S>>(motor));
    else
      throw ConfigError(
          "mpc.constraints.motor_thrust needs the rate-loop model (mpc.model: rate-loop)");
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
