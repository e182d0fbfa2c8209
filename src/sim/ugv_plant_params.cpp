// UgvPlantParams: validation and YAML read/write (the keys of config/ugv.yaml, section plant:).
#include <cmath>
#include <sstream>
#include <string>

#include "../util/text.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/sim/ugv_plant.hpp"

namespace ommpc::sim {

UgvKinematics parseUgvKinematics(const std::string& name) {
  if (name == "model") return UgvKinematics::Model;
  if (name == "exact") return UgvKinematics::Exact;
  throw ConfigError("ground-vehicle kinematics '" + name + "' is not one of: model, exact");
}

const char* toString(UgvKinematics kinematics) {
  return kinematics == UgvKinematics::Model ? "model" : "exact";
}

namespace {
using detail::formatNumber;

void require(bool ok, const std::string& what) {
  if (!ok) throw ConfigError("UgvPlantParams: " + what);
}

bool nonNegative(double x) {
  return std::isfinite(x) && x >= 0.0;
}

bool positive(double x) {
  return std::isfinite(x) && x > 0.0;
}

}  // namespace

void UgvPlantParams::validate() const {
  require(std::isfinite(integratorRate) && integratorRate >= 200.0 && integratorRate <= 1e5,
          "integrator_rate must lie in [200, 1e5] Hz (" + formatNumber(integratorRate) + ")");
  require(std::isfinite(latency) && latency >= 0.0 && latency <= 1.0,
          "latency must lie in [0, 1] s (" + formatNumber(latency) + ")");
  require(kinematics == UgvKinematics::Model || kinematics == UgvKinematics::Exact,
          "kinematics must be model or exact");
  // RK4 resolves a first-order lag when the step is at most half its time constant.
  const double minTau = 2.0 / integratorRate;
  require(std::isfinite(speed.timeConstant) && speed.timeConstant >= minTau &&
              speed.timeConstant <= 10.0,
          "speed.time_constant must lie in [2 / integrator_rate, 10] s (" +
              formatNumber(speed.timeConstant) + ")");
  require(positive(speed.max), "speed.max must be positive");
  require(positive(speed.maxAcceleration), "speed.max_acceleration must be positive");
  require(positive(speed.maxDeceleration), "speed.max_deceleration must be positive");
  require(std::isfinite(yawRate.timeConstant) && yawRate.timeConstant >= minTau &&
              yawRate.timeConstant <= 10.0,
          "yaw_rate.time_constant must lie in [2 / integrator_rate, 10] s (" +
              formatNumber(yawRate.timeConstant) + ")");
  require(positive(yawRate.max), "yaw_rate.max must be positive");
  require(nonNegative(slip.sigma), "slip.sigma must be >= 0");
  require(positive(slip.referenceSpeed), "slip.reference_speed must be positive");
  require(positive(slip.correlationTime), "slip.correlation_time must be positive");
  require(nonNegative(slip.lateralAccelerationGain), "slip.lateral_acceleration_gain must be >= 0");
  const UgvLocalizationParams& n = localization;
  for (const double s : {n.position, n.positionBias, n.heading, n.headingBias}) {
    require(nonNegative(s), "localization: standard deviations must be >= 0");
  }
}

void UgvPlantParams::read(const config::Reader& s) {
  s.get("integrator_rate", integratorRate, 200.0, 1e5);
  s.get("latency", latency, 0.0, 1.0);
  std::string kin = toString(kinematics);
  if (s.get("kinematics", kin, {"model", "exact"})) kinematics = parseUgvKinematics(kin);

  const config::Reader v = s.child("speed");
  v.get("time_constant", speed.timeConstant, 1e-3, 10.0);
  v.get("max", speed.max, 1e-3, 100.0);
  v.get("max_acceleration", speed.maxAcceleration, 1e-3, 100.0);
  v.get("max_deceleration", speed.maxDeceleration, 1e-3, 100.0);

  const config::Reader w = s.child("yaw_rate");
  w.get("time_constant", yawRate.timeConstant, 1e-3, 10.0);
  w.get("max", yawRate.max, 1e-3, 100.0);

  const config::Reader l = s.child("slip");
  l.get("sigma", slip.sigma, 0.0, 10.0);
  l.get("reference_speed", slip.referenceSpeed, 1e-3, 100.0);
  l.get("correlation_time", slip.correlationTime, 1e-3, 1e3);
  l.get("lateral_acceleration_gain", slip.lateralAccelerationGain, 0.0, 1.0);

  const config::Reader n = s.child("localization");
  n.get("position", localization.position, 0.0, 10.0);
  n.get("position_bias", localization.positionBias, 0.0, 10.0);
  n.get("heading", localization.heading, 0.0, 3.0);
  n.get("heading_bias", localization.headingBias, 0.0, 3.0);

  s.finish();
  try {
    validate();
  } catch (const ConfigError& err) {
    s.fail("", err.what());
  }
}

void UgvPlantParams::write(config::Writer& s) const {
  s.set("integrator_rate", integratorRate);
  s.set("latency", latency);
  s.set("kinematics", toString(kinematics));
  s.child("speed")
      .set("time_constant", speed.timeConstant)
      .set("max", speed.max)
      .set("max_acceleration", speed.maxAcceleration)
      .set("max_deceleration", speed.maxDeceleration);
  s.child("yaw_rate").set("time_constant", yawRate.timeConstant).set("max", yawRate.max);
  s.child("slip")
      .set("sigma", slip.sigma)
      .set("reference_speed", slip.referenceSpeed)
      .set("correlation_time", slip.correlationTime)
      .set("lateral_acceleration_gain", slip.lateralAccelerationGain);
  s.child("localization")
      .set("position", localization.position)
      .set("position_bias", localization.positionBias)
      .set("heading", localization.heading)
      .set("heading_bias", localization.headingBias);
}

}  // namespace ommpc::sim
