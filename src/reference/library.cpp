#include "ommpc/reference/library.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>

#include "../util/text.hpp"
#include "ommpc/errors.hpp"

namespace ommpc::reference {

namespace {
using detail::formatNumber;

constexpr double kPi = std::numbers::pi;

class Checker {
 public:
  explicit Checker(const char* who) : who_(who) {}
  void finite(double v, const char* field) const {
    if (!std::isfinite(v))
      fail(std::string(field) + " must be finite (got " + formatNumber(v) + ")");
  }
  void finite(const Eigen::Vector3d& v, const char* field) const {
    if (!v.allFinite()) fail(std::string(field) + " must be finite");
  }
  void positive(double v, const char* field) const {
    if (!(std::isfinite(v) && v > 0.0)) {
      fail(std::string(field) + " must be positive and finite (got " + formatNumber(v) + ")");
    }
  }
  void nonNegative(double v, const char* field) const {
    if (!(std::isfinite(v) && v >= 0.0)) {
      fail(std::string(field) + " must be >= 0 and finite (got " + formatNumber(v) + ")");
    }
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw ConfigError(std::string(who_) + "::Params: " + what);
  }

 private:
  const char* who_;
};

double clampTime(double t, double duration) {
  if (!(t > 0.0)) return 0.0;
  return t < duration ? t : duration;
}

}  // namespace

void validateDuration(const std::string& name, double duration) {
  if (!(std::isfinite(duration) && duration >= 0.0)) {
    throw ConfigError("trajectory '" + name + "': duration must be finite and >= 0 (got " +
                      formatNumber(duration) + ")");
  }
}

// ---- HelixFlips ---------------------------------------------------------------------------

void HelixFlips::Params::validate() const {
  const Checker c("HelixFlips");
  c.finite(centre, "centre");
  c.positive(radius, "radius");
  c.positive(loopRate, "loopRate");
  if (loops < 1 || loops > 100000) c.fail("loops must lie in [1, 100000]");
  c.finite(planeAngle, "planeAngle");
  c.finite(planeTurn, "planeTurn");
  c.finite(climb, "climb");
  c.positive(rampTime, "rampTime");
  c.nonNegative(hoverTime, "hoverTime");
  c.finite(heading, "heading");
  const double loopTime = 2.0 * kPi * loops / loopRate;
  if (loopTime < rampTime) {
    c.fail("the loops (" + formatNumber(loopTime) +
           " s at loopRate) must last at least rampTime (" + formatNumber(rampTime) + " s)");
  }
}

HelixFlips::HelixFlips() : HelixFlips(Params{}) {}

HelixFlips::HelixFlips(const Params& p) : p_(p) {
  p_.validate();
  phase_.start = p_.hoverTime;
  phase_.ramp = p_.rampTime;
  phase_.end = p_.hoverTime + p_.rampTime + 2.0 * kPi * p_.loops / p_.loopRate;
  duration_ = phase_.end + p_.hoverTime;
}

FlatOutput HelixFlips::evaluate(double t) const {
  const TimeJet tj = TimeJet::variable(clampTime(t, duration_));
  const TimeJet I = phase_.integral(tj);
  const TimeJet progress = I / phase_.total();
  const TimeJet phi = p_.loopRate * I - 0.5 * kPi;
  const TimeJet theta = p_.planeAngle + p_.planeTurn * progress;
  TimeJet sp, cp, st, ct;
  sincos(phi, sp, cp);
  sincos(theta, st, ct);
  const TimeJet rise = (0.5 * p_.climb) * (1.0 - cos((2.0 * kPi) * progress));
  const TimeJet x = p_.centre.x() + p_.radius * cp * ct;
  const TimeJet y = p_.centre.y() + p_.radius * cp * st;
  const TimeJet z = p_.centre.z() + rise + p_.radius * sp;
  return flatOutputFromJets(x, y, z, TimeJet(p_.heading));
}

// ---- VerticalCircleFlips ----------------------------------------------------------------

void VerticalCircleFlips::Params::validate() const {
  const Checker c("VerticalCircleFlips");
  if (axis != Axis::Pitch && axis != Axis::Roll) c.fail("axis must be Pitch or Roll");
  // the remaining fields are checked as the loop's
  try {
    loopParams(*this).validate();
  } catch (const ConfigError& e) {
    std::string what = e.what();
    const std::string prefix = "HelixFlips::Params: ";
    if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
    c.fail(what);
  }
}

HelixFlips::Params VerticalCircleFlips::loopParams(const Params& p) {
  HelixFlips::Params q;
  q.centre = p.centre;
  q.radius = p.radius;
  q.loopRate = p.loopRate;
  q.loops = p.loops;
  q.planeAngle = p.axis == Axis::Pitch ? p.heading : p.heading + 0.5 * kPi;
  q.planeTurn = 0.0;
  q.climb = 0.0;
  q.rampTime = p.rampTime;
  q.hoverTime = p.hoverTime;
  q.heading = p.heading;
  return q;
}

VerticalCircleFlips::VerticalCircleFlips() : VerticalCircleFlips(Params{}) {}

VerticalCircleFlips::VerticalCircleFlips(const Params& p)
    : p_((p.validate(), p)), loop_(loopParams(p)) {}

// ---- AcceleratingCircle -----------------------------------------------------------------

void AcceleratingCircle::Params::validate() const {
  const Checker c("AcceleratingCircle");
  c.finite(centre, "centre");
  c.positive(radius, "radius");
  c.positive(maxSpeed, "maxSpeed");
  c.positive(accelTime, "accelTime");
  c.positive(rampTime, "rampTime");
  c.nonNegative(hoverTime, "hoverTime");
  c.nonNegative(brakeDeceleration, "brakeDeceleration");
  c.positive(brakeRamp, "brakeRamp");
  c.finite(startAngle, "startAngle");
  c.finite(heading, "heading");
  if (headingMode != HeadingMode::Constant && headingMode != HeadingMode::AlongPath) {
    c.fail("headingMode must be Constant or AlongPath");
  }
  if (!(rampTime < accelTime)) {
    c.fail("rampTime (" + formatNumber(rampTime) + " s) must be shorter than accelTime (" +
           formatNumber(accelTime) + " s)");
  }
}

AcceleratingCircle::AcceleratingCircle() : AcceleratingCircle(Params{}) {}

AcceleratingCircle::AcceleratingCircle(const Params& p) : p_(p) {
  p_.validate();
  alpha_ = p_.maxSpeed / (p_.accelTime - 0.5 * p_.rampTime);
  duration_ = brakeStart();
  if (p_.brakeDeceleration > 0.0) {
    // speed after both ramps: maxSpeed + α T_b / 2 − β (t₃ − t₁) = 0
    const double Tb = p_.brakeRamp;
    brakeHold_ =
        brakeStart() + std::max(Tb, (p_.maxSpeed + 0.5 * alpha_ * Tb) / p_.brakeDeceleration);
    const double beta = (p_.maxSpeed + 0.5 * alpha_ * Tb) / (brakeHold_ - brakeStart());
    p_.brakeDeceleration = beta;  // (raised only if the ramp is longer than the braking)
    duration_ = brakeHold_ + Tb;
  }
}

FlatOutput AcceleratingCircle::evaluate(double t) const {
  const TimeJet tj = TimeJet::variable(clampTime(t, duration()));
  // arc length s = α T_r² S₂(τ/T_r): tangential acceleration α S(τ/T_r), speed α T_r S₁(τ/T_r)
  const double Tr = p_.rampTime;
  TimeJet arc = (alpha_ * Tr * Tr) * smoothStepIntegral2((tj - p_.hoverTime) / Tr);
  if (p_.brakeDeceleration > 0.0) {
    // tangential acceleration α S(·) − (α + β) S((t − t₁)/T_b) + β S((t − t₃)/T_b), integrated
    // twice: speed and arc length return to constant (zero speed) after t₃ + T_b.
    const double Tb = p_.brakeRamp, beta = p_.brakeDeceleration;
    arc = arc - ((alpha_ + beta) * Tb * Tb) * smoothStepIntegral2((tj - brakeStart()) / Tb) +
          (beta * Tb * Tb) * smoothStepIntegral2((tj - brakeHold_) / Tb);
  }
  const TimeJet theta = p_.startAngle + arc / p_.radius;
  TimeJet st, ct;
  sincos(theta, st, ct);
  const TimeJet x = p_.centre.x() + p_.radius * ct;
  const TimeJet y = p_.centre.y() + p_.radius * st;
  const TimeJet z(p_.centre.z());
  const TimeJet psi = p_.headingMode == HeadingMode::AlongPath ? theta + (0.5 * kPi + p_.heading)
                                                               : TimeJet(p_.heading);
  return flatOutputFromJets(x, y, z, psi);
}

// ---- Hover, Step --------------------------------------------------------------------------

void Hover::Params::validate() const {
  const Checker c("Hover");
  c.finite(position, "position");
  c.finite(heading, "heading");
  c.nonNegative(duration, "duration");
}

Hover::Hover() : Hover(Params{}) {}

Hover::Hover(const Params& p) : p_(p) {
  p_.validate();
}

TimeScaled::TimeScaled(TrajectoryPtr base, double scale) : base_(std::move(base)), scale_(scale) {
  if (!base_) throw ConfigError("TimeScaled: no trajectory");
  if (!(scale >= 0.1 && scale <= 10.0))
    throw ConfigError("TimeScaled: scale must be in [0.1, 10], got " + formatNumber(scale));
  name_ = base_->name() + "@" + formatNumber(scale);
}

FlatOutput TimeScaled::evaluate(double t) const {
  FlatOutput f = base_->evaluate(scale_ * t);
  const double s = scale_, s2 = s * s;
  f.v *= s;
  f.a *= s2;
  f.j *= s2 * s;
  f.s *= s2 * s2;
  f.headingRate *= s;
  return f;
}

FlatOutput Hover::evaluate(double /*t*/) const {
  FlatOutput f;
  f.p = p_.position;
  f.heading = p_.heading;
  return f;
}

void Step::Params::validate() const {
  const Checker c("Step");
  c.finite(position, "position");
  c.finite(step, "step");
  c.finite(heading, "heading");
  c.nonNegative(stepTime, "stepTime");
  c.nonNegative(duration, "duration");
  if (stepTime > duration) {
    c.fail("stepTime (" + formatNumber(stepTime) + " s) must not exceed duration (" +
           formatNumber(duration) + " s)");
  }
}

Step::Step() : Step(Params{}) {}

Step::Step(const Params& p) : p_(p) {
  p_.validate();
}

FlatOutput Step::evaluate(double t) const {
  FlatOutput f;
  f.p = clampTime(t, p_.duration) >= p_.stepTime ? Eigen::Vector3d(p_.position + p_.step)
                                                 : p_.position;
  f.heading = p_.heading;
  return f;
}

// ---- Polynomial ---------------------------------------------------------------------------

void Polynomial::Params::validate() const {
  const Checker c("Polynomial");
  c.finite(start, "start");
  c.finite(displacement, "displacement");
  c.finite(bump, "bump");
  c.finite(wiggle, "wiggle");
  c.finite(heading, "heading");
  c.finite(headingChange, "headingChange");
  c.positive(duration, "duration");
}

Polynomial::Polynomial() : Polynomial(Params{}) {}

Polynomial::Polynomial(const Params& p) : p_(p) {
  p_.validate();
}

FlatOutput Polynomial::evaluate(double t) const {
  const TimeJet tau = TimeJet::variable(clampTime(t, p_.duration)) / p_.duration;
  const TimeJet S = smoothStep(tau);
  const TimeJet q = tau * (1.0 - tau);
  const TimeJet q5 = q * q * q * q * q;
  // W peaks at ±(10/11)⁵/(√11 · 4⁵) (at 2τ − 1 = ±1/√11)
  static const double kW = 1024.0 * std::sqrt(11.0) / std::pow(10.0 / 11.0, 5);
  const TimeJet B = 1024.0 * q5;
  const TimeJet W = kW * q5 * (2.0 * tau - 1.0);
  TimeJet c[3];
  for (int i = 0; i < 3; ++i) {
    c[i] = p_.start[i] + p_.displacement[i] * S + p_.bump[i] * B + p_.wiggle[i] * W;
  }
  return flatOutputFromJets(c[0], c[1], c[2], p_.heading + p_.headingChange * S);
}

// ---- registry -----------------------------------------------------------------------------

std::vector<std::string> libraryNames() {
  return {"helix-flips", "vertical-circle-flips", "accelerating-circle", "hover", "step",
          "polynomial"};
}

TrajectoryPtr makeLibraryTrajectory(const std::string& name) {
  if (name == "helix-flips") return std::make_shared<const HelixFlips>();
  if (name == "vertical-circle-flips") return std::make_shared<const VerticalCircleFlips>();
  if (name == "accelerating-circle") return std::make_shared<const AcceleratingCircle>();
  if (name == "hover") return std::make_shared<const Hover>();
  if (name == "step") return std::make_shared<const Step>();
  if (name == "polynomial") return std::make_shared<const Polynomial>();
  std::string valid;
  for (const std::string& n : libraryNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw ConfigError("unknown trajectory '" + name + "'; the built-in ones are: " + valid);
}

}  // namespace ommpc::reference
