// QuadrotorPlantParams: its key table (the keys of config/quadrotor.yaml, section plant:), which
// reads, validates and writes it, and the cross-field checks.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "../util/text.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/config/schema.hpp"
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

const config::Schema<QuadrotorPlantParams>& quadrotorPlantSchema() {
  using P = QuadrotorPlantParams;
  using RC = RateControllerParams;
  using N = NoiseParams;
  static const config::Schema<P> schema = [] {
    config::Schema<P> s{
        {"", "mass", &P::mass, 0.05, 100.0, "kg"},
        {"", "gravity", &P::gravity, 0.1, 100.0, "m/s^2"},
        {"", "inertia", &P::inertia, 1e-7, 100.0, "J_xx, J_yy, J_zz, kg m^2"},
        {"", "inertia_products", &P::inertiaProducts, -100.0, 100.0, "J_xy, J_xz, J_yz, kg m^2"},
        {"", "integrator_rate", &P::integratorRate, 1000.0, 1e6, "RK4 steps per second, Hz"},
        {"", "latency", &P::latency, 0.0, 0.5, "command latency, s"},
    };
    s.nest("motor", &P::motor,
           config::Schema<MotorParams>{
               {"", "thrust_min", &MotorParams::thrustMin, 0.0, 1e4, "idle thrust per motor, N"},
               {"", "thrust_max", &MotorParams::thrustMax, 1e-3, 1e4, "thrust per motor, N"},
               {"", "tau_up", &MotorParams::tauUp, 1e-4, 1.0, "time constant, rising, s"},
               {"", "tau_down", &MotorParams::tauDown, 1e-4, 1.0, "time constant, falling, s"},
           });
    s.nest("mixer", &P::mixer,
           config::Schema<MixerParams>{
               {"", "arm_length", &MixerParams::armLength, 1e-3, 10.0, "centre to motor axis, m"},
               {"", "yaw_moment_coefficient", &MixerParams::yawMomentCoefficient, 1e-5, 1.0,
                "rotor drag torque / thrust, m"},
           });
    s.nest("rate_controller", &P::rateController,
           config::Schema<RC>{
               {"", "rate", &RC::rate, 10.0, 1e5, "body-rate loop, Hz"},
               {"", "p", &RC::kp, 0.0, 1e4, "K_p per axis, 1/s"},
               {"", "i", &RC::ki, 0.0, 1e5, "K_i per axis, 1/s^2"},
               {"", "d", &RC::kd, 0.0, 100.0, "K_d per axis"},
               {"", "integrator_limit", &RC::integratorLimit, 0.0, 1e5, "|I| bound, rad/s^2"},
               {"", "feedforward", &RC::feedForward, 0.0, 100.0, "K_ff per axis, 1/s"},
               {"", "d_cutoff", &RC::derivativeCutoff, 0.1, 1e4, "D-term low-pass, Hz"},
               {"", "inertia_feedforward", &RC::inertiaFeedForward, "add J dw_c/dt"},
               {"", "gyroscopic_feedforward", &RC::gyroscopicFeedForward, "add w x J w"},
           });
    s.nest("drag", &P::drag,
           config::Schema<DragParams>{
               {"", "linear", &DragParams::linear, 0.0, 100.0, "D per body axis, 1/s"},
               {"", "induced", &DragParams::induced, 0.0, 10.0,
                "thrust-proportional horizontal drag, s/m"},
           });
    s.nest("noise", &P::noise,
           config::Schema<N>{
               {"", "position", &N::position, 0.0, 10.0, "std, m"},
               {"", "position_bias", &N::positionBias, 0.0, 10.0, "std of the bias, m"},
               {"", "velocity", &N::velocity, 0.0, 10.0, "std, m/s"},
               {"", "velocity_bias", &N::velocityBias, 0.0, 10.0, "std of the bias, m/s"},
               {"", "attitude", &N::attitude, 0.0, 3.0, "std, rad"},
               {"", "attitude_bias", &N::attitudeBias, 0.0, 3.0, "std of the bias, rad"},
               {"", "gyro", &N::gyro, 0.0, 10.0, "std per rate-loop sample, rad/s"},
               {"", "gyro_bias", &N::gyroBias, 0.0, 10.0, "std of the bias, rad/s"},
           });
    s.nest("envelope", &P::envelope,
           config::Schema<EnvelopeParams>{
               {"", "max_position", &EnvelopeParams::maxPosition, 1.0, 1e9, "m"},
               {"", "max_speed", &EnvelopeParams::maxSpeed, 1.0, 1e6, "m/s"},
               {"", "max_rate", &EnvelopeParams::maxRate, 1.0, 1e5, "rad/s"},
           });
    return s;
  }();
  return schema;
}

namespace {
using detail::formatNumber;

void require(bool ok, const std::string& what) {
  if (!ok) throw ConfigError("QuadrotorPlantParams: " + what);
}

}  // namespace

void QuadrotorPlantParams::validate() const {
  quadrotorPlantSchema().validate(*this, "QuadrotorPlantParams");  // every key's range
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertiaMatrix(), Eigen::EigenvaluesOnly);
  const Eigen::Vector3d l = eig.eigenvalues();
  require(l.minCoeff() > 0.0,
          "the inertia matrix (with inertia_products) is not positive definite");
  const double slack = 1e-9 * l.sum();
  require(l[0] + l[1] >= l[2] - slack,
          "the inertia matrix violates the triangle inequality of a rigid body "
          "(principal moments " +
              formatNumber(l[0]) + ", " + formatNumber(l[1]) + ", " + formatNumber(l[2]) + ")");

  const double weight = mass * gravity;
  require(motor.thrustMax > motor.thrustMin, "motor.thrust_max must exceed motor.thrust_min");
  require(4.0 * motor.thrustMax > weight,
          "4 motor.thrust_max (" + formatNumber(4.0 * motor.thrustMax) +
              " N) must exceed the weight mass * gravity (" + formatNumber(weight) + " N)");
  require(4.0 * motor.thrustMin < weight,
          "4 motor.thrust_min (" + formatNumber(4.0 * motor.thrustMin) +
              " N) must be below the weight mass * gravity (" + formatNumber(weight) + " N)");
  const double minTau = 2.0 / integratorRate;
  require(motor.tauUp >= minTau, "motor.tau_up must lie in [2 / integrator_rate, 1] s");
  require(motor.tauDown >= minTau, "motor.tau_down must lie in [2 / integrator_rate, 1] s");

  const RateControllerParams& rc = rateController;
  require(rc.rate <= integratorRate,
          "rate_controller.rate must be positive and at most integrator_rate");
  require(rc.derivativeCutoff <= 0.5 * rc.rate,
          "rate_controller.d_cutoff must lie in (0, rate / 2]");
}

void QuadrotorPlantParams::read(const config::Reader& s) {
  quadrotorPlantSchema().read(s, *this);
  s.finish();
  try {
    validate();
  } catch (const ConfigError& err) {
    s.fail("", err.what());
  }
}

void QuadrotorPlantParams::write(config::Writer& s) const {
  quadrotorPlantSchema().write(s, *this);
}

}  // namespace ommpc::sim
