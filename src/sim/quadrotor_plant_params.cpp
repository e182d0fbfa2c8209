// QuadrotorPlantParams: validation and YAML read/write (the keys of config/quadrotor.yaml).
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <string>

#include "../util/text.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/sim/quadrotor_plant.hpp"

namespace ommpc::sim {

PlantMode parsePlantMode(const std::string& name) {
  if (name == "ideal") return PlantMode::Ideal;
  if (name == "realistic") return PlantMode::Realistic;
  throw ConfigError("plant mode '" + name + "' is not one of: ideal, realistic");
}

const char* toString(PlantMode mode) {
  return mode == PlantMode::Ideal ? "ideal" : "realistic";
}

Eigen::Matrix3d QuadrotorPlantParams::inertiaMatrix() const {
  Eigen::Matrix3d J;
  J << inertia[0], inertiaProducts[0], inertiaProducts[1],  //
      inertiaProducts[0], inertia[1], inertiaProducts[2],   //
      inertiaProducts[1], inertiaProducts[2], inertia[2];
  return J;
}

namespace {
using detail::formatNumber;

void require(bool ok, const std::string& what) {
  if (!ok) throw ConfigError("QuadrotorPlantParams: " + what);
}

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

}  // namespace

void QuadrotorPlantParams::validate() const {
  require(std::isfinite(mass) && mass > 0.0, "mass must be positive (" + formatNumber(mass) + ")");
  require(std::isfinite(gravity) && gravity > 0.0, "gravity must be positive");
  require(finite(inertia) && finite(inertiaProducts), "inertia must be finite");
  require((inertia.array() > 0.0).all(), "inertia: the moments must be positive");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertiaMatrix(), Eigen::EigenvaluesOnly);
  const Eigen::Vector3d l = eig.eigenvalues();
  require(l.minCoeff() > 0.0,
          "the inertia matrix (with inertia_products) is not positive definite");
  const double slack = 1e-9 * l.sum();
  require(l[0] + l[1] >= l[2] - slack,
          "the inertia matrix violates the triangle inequality of a rigid body "
          "(principal moments " +
              formatNumber(l[0]) + ", " + formatNumber(l[1]) + ", " + formatNumber(l[2]) + ")");
  require(std::isfinite(integratorRate) && integratorRate >= 1000.0,
          "integrator_rate must be at least 1000 Hz");
  require(std::isfinite(latency) && latency >= 0.0 && latency <= 0.5,
          "latency must lie in [0, 0.5] s");

  const double weight = mass * gravity;
  require(std::isfinite(motor.thrustMin) && motor.thrustMin >= 0.0,
          "motor.thrust_min must be >= 0");
  require(std::isfinite(motor.thrustMax) && motor.thrustMax > motor.thrustMin,
          "motor.thrust_max must exceed motor.thrust_min");
  require(4.0 * motor.thrustMax > weight,
          "4 motor.thrust_max (" + formatNumber(4.0 * motor.thrustMax) +
              " N) must exceed the weight mass * gravity (" + formatNumber(weight) + " N)");
  require(4.0 * motor.thrustMin < weight,
          "4 motor.thrust_min (" + formatNumber(4.0 * motor.thrustMin) +
              " N) must be below the weight mass * gravity (" + formatNumber(weight) + " N)");
  const double minTau = 2.0 / integratorRate;
  require(std::isfinite(motor.tauUp) && motor.tauUp >= minTau && motor.tauUp <= 1.0,
          "motor.tau_up must lie in [2 / integrator_rate, 1] s");
  require(std::isfinite(motor.tauDown) && motor.tauDown >= minTau && motor.tauDown <= 1.0,
          "motor.tau_down must lie in [2 / integrator_rate, 1] s");

  require(std::isfinite(mixer.armLength) && mixer.armLength > 0.0,
          "mixer.arm_length must be positive");
  require(std::isfinite(mixer.yawMomentCoefficient) && mixer.yawMomentCoefficient > 0.0,
          "mixer.yaw_moment_coefficient must be positive");

  const RateControllerParams& rc = rateController;
  require(std::isfinite(rc.rate) && rc.rate > 0.0 && rc.rate <= integratorRate,
          "rate_controller.rate must be positive and at most integrator_rate");
  require(finite(rc.kp) && (rc.kp.array() >= 0.0).all(), "rate_controller.p must be >= 0");
  require(finite(rc.ki) && (rc.ki.array() >= 0.0).all(), "rate_controller.i must be >= 0");
  require(finite(rc.kd) && (rc.kd.array() >= 0.0).all(), "rate_controller.d must be >= 0");
  require(finite(rc.integratorLimit) && (rc.integratorLimit.array() >= 0.0).all(),
          "rate_controller.integrator_limit must be >= 0");
  require(finite(rc.feedForward) && (rc.feedForward.array() >= 0.0).all(),
          "rate_controller.feedforward must be >= 0");
  require(std::isfinite(rc.derivativeCutoff) && rc.derivativeCutoff > 0.0 &&
              rc.derivativeCutoff <= 0.5 * rc.rate,
          "rate_controller.d_cutoff must lie in (0, rate / 2]");

  require(finite(drag.linear) && (drag.linear.array() >= 0.0).all(), "drag.linear must be >= 0");
  require(std::isfinite(drag.induced) && drag.induced >= 0.0, "drag.induced must be >= 0");

  const NoiseParams& n = noise;
  for (const double s : {n.position, n.positionBias, n.velocity, n.velocityBias, n.attitude,
                         n.attitudeBias, n.gyro, n.gyroBias}) {
    require(std::isfinite(s) && s >= 0.0, "noise: standard deviations must be >= 0");
  }
  require(std::isfinite(envelope.maxPosition) && envelope.maxPosition > 0.0,
          "envelope.max_position must be positive");
  require(std::isfinite(envelope.maxSpeed) && envelope.maxSpeed > 0.0,
          "envelope.max_speed must be positive");
  require(std::isfinite(envelope.maxRate) && envelope.maxRate > 0.0,
          "envelope.max_rate must be positive");
}

void QuadrotorPlantParams::read(const config::Reader& s) {
  s.get("mass", mass, 0.05, 100.0);
  s.get("gravity", gravity, 0.1, 100.0);
  s.get("inertia", inertia, 1e-7, 100.0);
  s.get("inertia_products", inertiaProducts, -100.0, 100.0);
  s.get("integrator_rate", integratorRate, 1000.0, 1e6);
  s.get("latency", latency, 0.0, 0.5);

  const config::Reader m = s.child("motor");
  m.get("thrust_min", motor.thrustMin, 0.0, 1e4);
  m.get("thrust_max", motor.thrustMax, 1e-3, 1e4);
  m.get("tau_up", motor.tauUp, 1e-4, 1.0);
  m.get("tau_down", motor.tauDown, 1e-4, 1.0);

  const config::Reader x = s.child("mixer");
  x.get("arm_length", mixer.armLength, 1e-3, 10.0);
  x.get("yaw_moment_coefficient", mixer.yawMomentCoefficient, 1e-5, 1.0);

  const config::Reader r = s.child("rate_controller");
  RateControllerParams& rc = rateController;
  r.get("rate", rc.rate, 10.0, 1e5);
  r.get("p", rc.kp, 0.0, 1e4);
  r.get("i", rc.ki, 0.0, 1e5);
  r.get("d", rc.kd, 0.0, 100.0);
  r.get("integrator_limit", rc.integratorLimit, 0.0, 1e5);
  r.get("feedforward", rc.feedForward, 0.0, 100.0);
  r.get("d_cutoff", rc.derivativeCutoff, 0.1, 1e4);
  r.get("inertia_feedforward", rc.inertiaFeedForward);
  r.get("gyroscopic_feedforward", rc.gyroscopicFeedForward);

  const config::Reader d = s.child("drag");
  d.get("linear", drag.linear, 0.0, 100.0);
  d.get("induced", drag.induced, 0.0, 10.0);

  const config::Reader n = s.child("noise");
  n.get("position", noise.position, 0.0, 10.0);
  n.get("position_bias", noise.positionBias, 0.0, 10.0);
  n.get("velocity", noise.velocity, 0.0, 10.0);
  n.get("velocity_bias", noise.velocityBias, 0.0, 10.0);
  n.get("attitude", noise.attitude, 0.0, 3.0);
  n.get("attitude_bias", noise.attitudeBias, 0.0, 3.0);
  n.get("gyro", noise.gyro, 0.0, 10.0);
  n.get("gyro_bias", noise.gyroBias, 0.0, 10.0);

  const config::Reader e = s.child("envelope");
  e.get("max_position", envelope.maxPosition, 1.0, 1e9);
  e.get("max_speed", envelope.maxSpeed, 1.0, 1e6);
  e.get("max_rate", envelope.maxRate, 1.0, 1e5);

  s.finish();
  try {
    validate();
  } catch (const ConfigError& err) {
    s.fail("", err.what());
  }
}

void QuadrotorPlantParams::write(config::Writer& s) const {
  s.set("mass", mass);
  s.set("gravity", gravity);
  s.set("inertia", inertia);
  s.set("inertia_products", inertiaProducts);
  s.set("integrator_rate", integratorRate);
  s.set("latency", latency);
  s.child("motor")
      .set("thrust_min", motor.thrustMin)
      .set("thrust_max", motor.thrustMax)
      .set("tau_up", motor.tauUp)
      .set("tau_down", motor.tauDown);
  s.child("mixer")
      .set("arm_length", mixer.armLength)
      .set("yaw_moment_coefficient", mixer.yawMomentCoefficient);
  const RateControllerParams& rc = rateController;
  s.child("rate_controller")
      .set("rate", rc.rate)
      .set("p", rc.kp)
      .set("i", rc.ki)
      .set("d", rc.kd)
      .set("integrator_limit", rc.integratorLimit)
      .set("feedforward", rc.feedForward)
      .set("d_cutoff", rc.derivativeCutoff)
      .set("inertia_feedforward", rc.inertiaFeedForward)
      .set("gyroscopic_feedforward", rc.gyroscopicFeedForward);
  s.child("drag").set("linear", drag.linear).set("induced", drag.induced);
  s.child("noise")
      .set("position", noise.position)
      .set("position_bias", noise.positionBias)
      .set("velocity", noise.velocity)
      .set("velocity_bias", noise.velocityBias)
      .set("attitude", noise.attitude)
      .set("attitude_bias", noise.attitudeBias)
      .set("gyro", noise.gyro)
      .set("gyro_bias", noise.gyroBias);
  s.child("envelope")
      .set("max_position", envelope.maxPosition)
      .set("max_speed", envelope.maxSpeed)
      .set("max_rate", envelope.maxRate);
}

}  // namespace ommpc::sim
