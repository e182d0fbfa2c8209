// QuadrotorPlant: rigid body + rate loop + mixer + motors + drag + latency + estimate noise.
// See include/ommpc/sim/quadrotor_plant.hpp and docs/simulator.md.
#include "ommpc/sim/quadrotor_plant.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "ommpc/errors.hpp"

namespace ommpc::sim {

namespace {

constexpr double kTimeEps = 1e-9;  // s: times closer than this are the same instant
constexpr double kPi = std::numbers::pi;

// Sign patterns of the X mixer (see wrench()): τ_x = a hx·T, τ_y = a hy·T, τ_z = κ hz·T.
const Eigen::Vector4d kHx(-1.0, 1.0, 1.0, -1.0);
const Eigen::Vector4d kHy(-1.0, 1.0, -1.0, 1.0);
const Eigen::Vector4d kHz(-1.0, -1.0, 1.0, 1.0);

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// J_r⁻¹(θ) ω to second order in θ: the RKMK correction that keeps RK4 of order 4.
Eigen::Vector3d dexpInv(const Eigen::Vector3d& theta, const Eigen::Vector3d& w) {
  const Eigen::Vector3d tw = theta.cross(w);
  return w + 0.5 * tw + (1.0 / 12.0) * theta.cross(tw);
}

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

template <class Rng>
Eigen::Vector3d gaussian3(std::normal_distribution<double>& n, Rng& rng) {
  const double a = n(rng);
  const double b = n(rng);
  const double c = n(rng);
  return Eigen::Vector3d(a, b, c);
}

}  // namespace

QuadrotorPlant::QuadrotorPlant(const QuadrotorPlantParams& params, PlantMode mode,
                               std::uint64_t seed)
    : params_(params), mode_(mode), seed_(seed) {
  params_.validate();
  J_ = params_.inertiaMatrix();
  Jinv_ = J_.inverse();
  h_ = 1.0 / params_.integratorRate;
  tick_ = 1.0 / params_.rateController.rate;
  armA_ = params_.mixer.armLength / std::sqrt(2.0);
  gravity_ = Eigen::Vector3d(0.0, 0.0, -params_.gravity);
  applied_ = Input(params_.gravity, 0.0, 0.0, 0.0);
  reset(models::Quadrotor().manifold().identity());
}

void QuadrotorPlant::reseed() {
  estimateRng_.seed(seed_);
  gyroRng_.seed(splitmix64(seed_));
  estimateNormal_.reset();
  gyroNormal_.reset();
  if (mode_ == PlantMode::Ideal) {
    positionBias_.setZero();
    velocityBias_.setZero();
    attitudeBias_.setZero();
    gyroBias_.setZero();
    return;
  }
  const NoiseParams& n = params_.noise;
  positionBias_ = n.positionBias * gaussian3(estimateNormal_, estimateRng_);
  velocityBias_ = n.velocityBias * gaussian3(estimateNormal_, estimateRng_);
  attitudeBias_ = n.attitudeBias * gaussian3(estimateNormal_, estimateRng_);
  gyroBias_ = n.gyroBias * gaussian3(gyroNormal_, gyroRng_);
}

Eigen::Matrix<double, 9, 1> QuadrotorPlant::estimateBias() const {
  Eigen::Matrix<double, 9, 1> b;
  b << positionBias_, velocityBias_, attitudeBias_;
  return b;
}

void QuadrotorPlant::reset(const Point& x0) {
  reset(x0, Input(params_.gravity, 0.0, 0.0, 0.0));
}

void QuadrotorPlant::reset(const Point& x0, const Input& u0) {
  PlantState s;
  s.p = x0.get<"p">();
  s.v = x0.get<"v">();
  s.R = x0.get<"R">();
  s.omega.setZero();
  detail::requireFinite(u0, "QuadrotorPlant::reset: u0");
  // Motors in steady state for u0 with zero rate error (no torque at rest).
  const Eigen::Vector4d sp = mix(params_.mass * u0[0], Eigen::Vector3d::Zero());
  s.motorThrust = sp;
  reset(s, u0);
}

void QuadrotorPlant::reset(const PlantState& s, const Input& u0) {
  detail::requireFinite(s.p, "QuadrotorPlant::reset: p");
  detail::requireFinite(s.v, "QuadrotorPlant::reset: v");
  detail::requireFinite(s.omega, "QuadrotorPlant::reset: omega");
  detail::requireFinite(s.motorThrust, "QuadrotorPlant::reset: motor thrust");
  detail::requireFinite(u0, "QuadrotorPlant::reset: u0");
  SO3().validate(s.R);
  PlantState next = s;
  if (mode_ == PlantMode::Ideal) {
    next.omega = u0.tail<3>();
    next.motorThrust.setConstant(0.25 * params_.mass * u0[0]);
  } else {
    const double lo = params_.motor.thrustMin;
    const double hi = params_.motor.thrustMax;
    if ((next.motorThrust.array() < lo).any() || (next.motorThrust.array() > hi).any()) {
      throw Error(
          "QuadrotorPlant::reset: motor thrusts must lie in [motor.thrust_min, "
          "motor.thrust_max] = [" +
          fmt(lo) + ", " + fmt(hi) + "] N");
    }
  }
  checkEnvelope(next);
  state_ = next;
  t_ = 0.0;
  nextTick_ = 0;
  applied_ = u0;
  setpoints_ = state_.motorThrust;
  motorsOverridden_ = false;
  integral_.setZero();
  derivFiltered_.setZero();
  prevGyro_.setZero();
  prevRateCommand_.setZero();
  saturation_.setZero();
  firstTick_ = true;
  cmdHead_ = 0;
  cmdCount_ = 0;
  reseed();
}

void QuadrotorPlant::command(const Input& u) {
  detail::requireFinite(u, "QuadrotorPlant::command: u");
  if (mode_ == PlantMode::Ideal) {
    applied_ = u;
    state_.omega = u.tail<3>();
    state_.motorThrust.setConstant(0.25 * params_.mass * u[0]);
    return;
  }
  if (cmdCount_ == kCommandBufferCapacity) {
    throw Error("QuadrotorPlant::command: more than " + std::to_string(kCommandBufferCapacity) +
                " commands wait for their latency (" + fmt(params_.latency) +
                " s); advance the plant between commands");
  }
  const int idx = (cmdHead_ + cmdCount_) % kCommandBufferCapacity;
  cmdTime_[static_cast<std::size_t>(idx)] = t_;
  cmd_[static_cast<std::size_t>(idx)] = u;
  ++cmdCount_;
}

void QuadrotorPlant::overrideMotors(const Eigen::Vector4d& setpoints) {
  detail::requireFinite(setpoints, "QuadrotorPlant::overrideMotors: setpoints");
  if (mode_ != PlantMode::Realistic) {
    throw Error("QuadrotorPlant::overrideMotors: the ideal plant has no motors");
  }
  setpoints_ = setpoints.cwiseMax(params_.motor.thrustMin).cwiseMin(params_.motor.thrustMax);
  motorsOverridden_ = true;
}

void QuadrotorPlant::releaseMotors() {
  motorsOverridden_ = false;
}

Eigen::Vector4d QuadrotorPlant::wrench(const Eigen::Vector4d& T) const {
  return Eigen::Vector4d(T.sum(), armA_ * kHx.dot(T), armA_ * kHy.dot(T),
                         params_.mixer.yawMomentCoefficient * kHz.dot(T));
}

Eigen::Vector4d QuadrotorPlant::mix(double collective, const Eigen::Vector3d& torque,
                                    Eigen::Vector3d* saturation) const {
  const double tMin = params_.motor.thrustMin;
  const double tMax = params_.motor.thrustMax;
  const double range = tMax - tMin;
  const double kappa = params_.mixer.yawMomentCoefficient;
  Eigen::Vector3d sat = Eigen::Vector3d::Zero();
  auto sign = [](double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); };

  // Roll and pitch first: scaled down only if their spread alone exceeds the motor range, then
  // the collective is shifted (airmode-like) so that every motor fits.
  Eigen::Vector4d rp = (torque[0] / (4.0 * armA_)) * kHx + (torque[1] / (4.0 * armA_)) * kHy;
  const double spreadRp = rp.maxCoeff() - rp.minCoeff();
  if (spreadRp > range) {
    rp *= range / spreadRp;
    sat[0] = sign(torque[0]);
    sat[1] = sign(torque[1]);
  }
  Eigen::Vector4d T = Eigen::Vector4d::Constant(0.25 * collective) + rp;
  const double hi = T.maxCoeff();
  if (hi > tMax) T.array() -= hi - tMax;
  const double lo = T.minCoeff();
  if (lo < tMin) T.array() += tMin - lo;
  // Then yaw, in the headroom that is left: the largest fraction s ∈ [0, 1] of the yaw
  // pattern with T + s yaw inside [T_min, T_max] (yaw never moves the collective).
  const Eigen::Vector4d yaw = (torque[2] / (4.0 * kappa)) * kHz;
  double s = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (yaw[i] > 0.0) s = std::min(s, (tMax - T[i]) / yaw[i]);
    if (yaw[i] < 0.0) s = std::min(s, (tMin - T[i]) / yaw[i]);
  }
  s = std::max(s, 0.0);
  if (s < 1.0) sat[2] = sign(torque[2]);
  T += s * yaw;
  T = T.cwiseMax(tMin).cwiseMin(tMax);
  if (saturation) *saturation = sat;
  return T;
}

void QuadrotorPlant::rateLoopTick() {
  const double now = t_;
  // Commands whose latency has elapsed (the newest of them wins).
  while (cmdCount_ > 0 &&
         cmdTime_[static_cast<std::size_t>(cmdHead_)] + params_.latency <= now + kTimeEps) {
    applied_ = cmd_[static_cast<std::size_t>(cmdHead_)];
    cmdHead_ = (cmdHead_ + 1) % kCommandBufferCapacity;
    --cmdCount_;
  }
  const RateControllerParams& rc = params_.rateController;
  const Eigen::Vector3d gyro =
      state_.omega + gyroBias_ + params_.noise.gyro * gaussian3(gyroNormal_, gyroRng_);
  const Eigen::Vector3d wc = applied_.tail<3>();
  if (firstTick_) {
    prevGyro_ = gyro;
    prevRateCommand_ = wc;
    firstTick_ = false;
  }
  const Eigen::Vector3d e = wc - gyro;
  // Derivative on the measurement, first-order low-pass (PX4: MC_DTERM_CUTOFF).
  const double alpha = tick_ / (tick_ + 1.0 / (2.0 * kPi * rc.derivativeCutoff));
  derivFiltered_ += alpha * ((gyro - prevGyro_) / tick_ - derivFiltered_);
  // Integrator: frozen in the direction the mixer saturated, clamped to its limit.
  for (int i = 0; i < 3; ++i) {
    const bool blocked =
        (saturation_[i] > 0.0 && e[i] > 0.0) || (saturation_[i] < 0.0 && e[i] < 0.0);
    if (!blocked) integral_[i] += rc.ki[i] * e[i] * tick_;
    integral_[i] = std::clamp(integral_[i], -rc.integratorLimit[i], rc.integratorLimit[i]);
  }
  Eigen::Vector3d acc = rc.kp.cwiseProduct(e) + integral_ - rc.kd.cwiseProduct(derivFiltered_) +
                        rc.feedForward.cwiseProduct(wc);
  if (rc.inertiaFeedForward) acc += (wc - prevRateCommand_) / tick_;
  Eigen::Vector3d torque = J_ * acc;
  if (rc.gyroscopicFeedForward) torque += gyro.cross(J_ * gyro);
  const Eigen::Vector4d sp = mix(params_.mass * applied_[0], torque, &saturation_);
  if (!motorsOverridden_) setpoints_ = sp;
  prevGyro_ = gyro;
  prevRateCommand_ = wc;
}

void QuadrotorPlant::derivative(const Eigen::Matrix3d& R0, const Vec16& y, Vec16& dy) const {
  const Eigen::Vector3d v = y.segment<3>(3);
  const Eigen::Vector3d theta = y.segment<3>(6);
  const Eigen::Matrix3d R = R0 * so3::expMatrix(theta);
  dy.segment<3>(0) = v;
  if (mode_ == PlantMode::Ideal) {
    const Eigen::Vector3d w = applied_.tail<3>();
    dy.segment<3>(3) = gravity_ + applied_[0] * R.col(2);
    dy.segment<3>(6) = dexpInv(theta, w);
    dy.segment<7>(9).setZero();
    return;
  }
  const Eigen::Vector3d w = y.segment<3>(9);
  const Eigen::Vector4d T = y.segment<4>(12);
  const MotorParams& m = params_.motor;
  for (int i = 0; i < 4; ++i) {
    const double d = setpoints_[i] - T[i];
    dy[12 + i] = d / (d >= 0.0 ? m.tauUp : m.tauDown);
  }
  const Eigen::Vector4d W = wrench(T);
  const Eigen::Vector3d tau = W.tail<3>();
  dy.segment<3>(9) = Jinv_ * (tau - w.cross(J_ * w));
  const double aT = W[0] / params_.mass;
  const Eigen::Vector3d vb = R.transpose() * v;
  Eigen::Vector3d ab = -params_.drag.linear.cwiseProduct(vb);
  ab[0] -= params_.drag.induced * aT * vb[0];
  ab[1] -= params_.drag.induced * aT * vb[1];
  ab[2] += aT;
  dy.segment<3>(3) = gravity_ + R * ab;
  dy.segment<3>(6) = dexpInv(theta, w);
}

void QuadrotorPlant::checkEnvelope(const PlantState& s) const {
  const EnvelopeParams& e = params_.envelope;
  const bool finite = s.p.allFinite() && s.v.allFinite() && s.omega.allFinite() &&
                      s.motorThrust.allFinite() && s.R.quaternion().coeffs().allFinite();
  if (finite && s.p.norm() <= e.maxPosition && s.v.norm() <= e.maxSpeed &&
      s.omega.norm() <= e.maxRate) [[likely]] {
    return;
  }
  // Only now build a message (allocates).
  const std::string when = " at t = " + fmt(t_) + " s";
  if (!finite) {
    throw Error("QuadrotorPlant: the simulation diverged" + when +
                ": the state became non-finite (NaN or infinity)");
  }
  if (s.p.norm() > e.maxPosition) {
    throw Error("QuadrotorPlant: the simulation left its envelope" + when + ": |p| = " +
                fmt(s.p.norm()) + " m > envelope.max_position = " + fmt(e.maxPosition) + " m");
  }
  if (s.v.norm() > e.maxSpeed) {
    throw Error("QuadrotorPlant: the simulation left its envelope" + when + ": |v| = " +
                fmt(s.v.norm()) + " m/s > envelope.max_speed = " + fmt(e.maxSpeed) + " m/s");
  }
  throw Error("QuadrotorPlant: the simulation left its envelope" + when + ": |omega| = " +
              fmt(s.omega.norm()) + " rad/s > envelope.max_rate = " + fmt(e.maxRate) + " rad/s");
}

void QuadrotorPlant::integrate(double h) {
  Vec16 y;
  y.segment<3>(0) = state_.p;
  y.segment<3>(3) = state_.v;
  y.segment<3>(6).setZero();
  y.segment<3>(9) = state_.omega;
  y.segment<4>(12) = state_.motorThrust;
  const Eigen::Matrix3d R0 = state_.R.matrix();
  Vec16 k1, k2, k3, k4, yi;
  derivative(R0, y, k1);
  yi = y + (0.5 * h) * k1;
  derivative(R0, yi, k2);
  yi = y + (0.5 * h) * k2;
  derivative(R0, yi, k3);
  yi = y + h * k3;
  derivative(R0, yi, k4);
  y += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);

  PlantState next;
  next.p = y.segment<3>(0);
  next.v = y.segment<3>(3);
  const Eigen::Vector3d theta = y.segment<3>(6);
  next.R = Rotation::fromUnitQuaternionUnchecked(state_.R.quaternion() * so3::expQuaternion(theta));
  next.omega = mode_ == PlantMode::Ideal ? Eigen::Vector3d(applied_.tail<3>())
                                         : Eigen::Vector3d(y.segment<3>(9));
  next.motorThrust = y.segment<4>(12);
  checkEnvelope(next);
  state_ = next;
}

void QuadrotorPlant::advance(double duration) {
  if (!std::isfinite(duration)) {
    throw NonFiniteError("QuadrotorPlant::advance: duration is not finite");
  }
  if (duration < 0.0) {
    throw Error("QuadrotorPlant::advance: duration must be >= 0, got " + fmt(duration));
  }
  const bool realistic = mode_ == PlantMode::Realistic;
  const double target = t_ + duration;
  while (target - t_ > kTimeEps) {
    if (realistic) {
      const double tickTime = static_cast<double>(nextTick_) * tick_;
      if (t_ >= tickTime - kTimeEps) {
        t_ = std::max(t_, tickTime);
        rateLoopTick();
        ++nextTick_;
        continue;
      }
    }
    double tEnd = std::min(t_ + h_, target);
    if (realistic) tEnd = std::min(tEnd, static_cast<double>(nextTick_) * tick_);
    integrate(tEnd - t_);
    t_ = tEnd;
  }
  t_ = std::max(t_, target);
}

QuadrotorPlant::Point QuadrotorPlant::trueModelState() const {
  return Point(state_.p, state_.v, state_.R);
}

QuadrotorPlant::Point QuadrotorPlant::estimate() {
  if (mode_ == PlantMode::Ideal) return trueModelState();
  const NoiseParams& n = params_.noise;
  const Eigen::Vector3d np = gaussian3(estimateNormal_, estimateRng_);
  const Eigen::Vector3d nv = gaussian3(estimateNormal_, estimateRng_);
  const Eigen::Vector3d nr = gaussian3(estimateNormal_, estimateRng_);
  const Eigen::Vector3d dth = attitudeBias_ + n.attitude * nr;
  return Point(
      state_.p + positionBias_ + n.position * np, state_.v + velocityBias_ + n.velocity * nv,
      Rotation::fromUnitQuaternionUnchecked(state_.R.quaternion() * so3::expQuaternion(dth)));
}

QuadrotorPlant::Input QuadrotorPlant::actualInput() const {
  if (mode_ == PlantMode::Ideal) return applied_;
  Input u;
  u[0] = state_.motorThrust.sum() / params_.mass;
  u.tail<3>() = state_.omega;
  return u;
}

}  // namespace ommpc::sim
