// UgvPlantParams: its key table (the keys of config/ugv.yaml, section plant:), which reads,
// validates and writes it, and the cross-field checks.
#include <cmath>
#include <string>

#include "../util/text.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/config/schema.hpp"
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

const config::Schema<UgvPlantParams>& ugvPlantSchema() {
  using P = UgvPlantParams;
  using V = UgvSpeedParams;
  using W = UgvYawRateParams;
  using S = UgvSlipParams;
  using L = UgvLocalizationParams;
  static const config::Schema<P> schema = [] {
    config::Schema<P> s{
        {"", "integrator_rate", &P::integratorRate, 200.0, 1e5, "RK4 steps per second, Hz"},
        {"", "latency", &P::latency, 0.0, 1.0, "command latency, s"},
        {"",
         "kinematics",
         &P::kinematics,
         {"model", "exact"},
         "heading kinematics: the MPC's model or the exact rate about the normal"},
    };
    s.nest("speed", &P::speed,
           config::Schema<V>{
               {"", "time_constant", &V::timeConstant, 1e-3, 10.0, "speed lag, s"},
               {"", "max", &V::max, 1e-3, 100.0, "|v| bound, m/s"},
               {"", "max_acceleration", &V::maxAcceleration, 1e-3, 100.0, "m/s^2"},
               {"", "max_deceleration", &V::maxDeceleration, 1e-3, 100.0, "m/s^2"},
           });
    s.nest("yaw_rate", &P::yawRate,
           config::Schema<W>{
               {"", "time_constant", &W::timeConstant, 1e-3, 10.0, "yaw-rate lag, s"},
               {"", "max", &W::max, 1e-3, 100.0, "|w| bound, rad/s"},
           });
    s.nest("slip", &P::slip,
           config::Schema<S>{
               {"", "sigma", &S::sigma, 0.0, 10.0, "lateral slip std at reference_speed, m/s"},
               {"", "reference_speed", &S::referenceSpeed, 1e-3, 100.0, "m/s"},
               {"", "correlation_time", &S::correlationTime, 1e-3, 1e3, "s"},
               {"", "lateral_acceleration_gain", &S::lateralAccelerationGain, 0.0, 1.0,
                "outward slip per lateral acceleration, s"},
           });
    s.nest("localization", &P::localization,
           config::Schema<L>{
               {"", "position", &L::position, 0.0, 10.0, "std per axis, m"},
               {"", "position_bias", &L::positionBias, 0.0, 10.0, "std of the bias, m"},
               {"", "heading", &L::heading, 0.0, 3.0, "std, rad"},
               {"", "heading_bias", &L::headingBias, 0.0, 3.0, "std of the bias, rad"},
           });
    return s;
  }();
  return schema;
}

namespace {
using detail::formatNumber;

void require(bool ok, const std::string& what) {
  if (!ok) throw ConfigError("UgvPlantParams: " + what);
}

}  // namespace

void UgvPlantParams::validate() const {
  ugvPlantSchema().validate(*this, "UgvPlantParams");  // every key's range
  // RK4 resolves a first-order lag when the step is at most half its time constant.
  const double minTau = 2.0 / integratorRate;
  require(speed.timeConstant >= minTau,
          "speed.time_constant must lie in [2 / integrator_rate, 10] s (" +
              formatNumber(speed.timeConstant) + ")");
  require(yawRate.timeConstant >= minTau,
          "yaw_rate.time_constant must lie in [2 / integrator_rate, 10] s (" +
              formatNumber(yawRate.timeConstant) + ")");
}

void UgvPlantParams::read(const config::Reader& s) {
  ugvPlantSchema().read(s, *this);
  s.finish();
  try {
    validate();
  } catch (const ConfigError& err) {
    s.fail("", err.what());
  }
}

void UgvPlantParams::write(config::Writer& s) const {
  ugvPlantSchema().write(s, *this);
}

}  // namespace ommpc::sim
