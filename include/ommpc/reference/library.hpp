#pragma once
/// \file library.hpp
/// Built-in trajectories (flat outputs, see trajectory.hpp) and the tools they are written with:
/// C⁴ smooth steps and ramped phases (valid for doubles and jets), and FormulaTrajectory, which
/// turns one formula of a Jet time into a Trajectory with exact derivatives up to snap.
///
/// | name                    | class                | what                                       |
/// |-------------------------|----------------------|--------------------------------------------|
/// | `helix-flips`           | HelixFlips           | loops on a vertical circle whose plane      |
/// |                         |                      | turns about z while the centre climbs and  |
/// |                         |                      | descends: flips about a turning axis       |
/// | `vertical-circle-flips` | VerticalCircleFlips  | loops on a fixed vertical circle (pitch or |
/// |                         |                      | roll flips)                                |
/// | `accelerating-circle`   | AcceleratingCircle   | horizontal circle r = 1.3 m, speed 0 → 5   |
/// |                         |                      | m/s linearly (≈ 2 g centripetal at the end) |
/// | `hover`                 | Hover                | hold a point                               |
/// | `step`                  | Step                 | hold, then a position step (discontinuous) |
/// | `polynomial`            | Polynomial           | smooth rest-to-rest 3-D polynomial, tilt    |
/// |                         |                      | within ±30° (for Euler-angle MPCs too)     |
///
/// Coordinates are those of the default ENU world (z up, heights positive); for a NED model
/// convert the flat outputs (x ↔ y, z ↦ −z, ψ ↦ π/2 − ψ). Every class validates its Params
/// (ConfigError naming the field), evaluate() never allocates, and time outside
/// [0, duration()] is clamped. The flip trajectories start and end hovering at the bottom of
/// the loop and ramp the loop rate in and out with the C⁴ smooth step, so the snap (and with it
/// the reference body acceleration) is continuous. Their default aggressiveness follows the
/// paper's experiments: collective thrust up to ≈ 3.7 g, body rates up to ≈ 670°/s, full 360°
/// rotations in pitch (and, for the helix, in roll), thrust far from free fall (≥ 2 m/s² with
/// margin), and ≥ 2 m/s² / 1 rad/s margins to the default model limits (see docs/reference.md).
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "ommpc/reference/jet.hpp"
#include "ommpc/reference/trajectory.hpp"

namespace ommpc::reference {

using TimeJet = Jet<4>;

// ---------------------------------------------------------------------------------------------
// Smooth steps (x ≤ 0 → 0, x ≥ 1 → 1) and their integrals, for double and Jet arguments.

/// The value of a double or a jet (for branching in formulas written for both).
inline double valueOf(double x) {
  return x;
}
template <int N>
double valueOf(const Jet<N>& x) {
  return x.value();
}

/// S(x) = x⁵(126 − 420x + 540x² − 315x³ + 70x⁴): S(0) = 0, S(1) = 1, S⁽ᵏ⁾(0) = S⁽ᵏ⁾(1) = 0
/// for k = 1..4 (C⁴). Constant outside [0, 1].
template <class T>
T smoothStep(const T& x) {
  if (!(valueOf(x) > 0.0)) return T(0.0);
  if (valueOf(x) >= 1.0) return T(1.0);
  const T x2 = x * x;
  return x2 * x2 * x * (126.0 + x * (-420.0 + x * (540.0 + x * (-315.0 + 70.0 * x))));
}
/// S₁(x) = ∫₀ˣ S: 21x⁶ − 60x⁷ + 67.5x⁸ − 35x⁹ + 7x¹⁰ on [0, 1], ½ + (x − 1) beyond.
template <class T>
T smoothStepIntegral(const T& x) {
  if (!(valueOf(x) > 0.0)) return T(0.0);
  if (valueOf(x) >= 1.0) return x - 0.5;
  const T x2 = x * x;
  const T x6 = x2 * x2 * x2;
  return x6 * (21.0 + x * (-60.0 + x * (67.5 + x * (-35.0 + 7.0 * x))));
}
/// S₂(x) = ∫₀ˣ S₁: 3x⁷ − 7.5x⁸ + 7.5x⁹ − 3.5x¹⁰ + (7/11)x¹¹ on [0, 1], then
/// 3/22 + (x − 1)/2 + (x − 1)²/2.
template <class T>
T smoothStepIntegral2(const T& x) {
  if (!(valueOf(x) > 0.0)) return T(0.0);
  if (valueOf(x) >= 1.0) {
    const T y = x - 1.0;
    return 3.0 / 22.0 + 0.5 * y + 0.5 * y * y;
  }
  const T x2 = x * x;
  const T x7 = x2 * x2 * x2 * x;
  return x7 * (3.0 + x * (-7.5 + x * (7.5 + x * (-3.5 + (7.0 / 11.0) * x))));
}

/// A rate that ramps 0 → 1 on [start, start + ramp] with S, holds 1, and ramps back to 0 on
/// [end − ramp, end]; `integral(t)` is its integral from `start` (a smooth "phase" that starts
/// and stops with zero derivatives up to the 5th). Requires 0 < ramp and 2·ramp ≤ end − start.
struct RampedPhase {
  double start = 0.0;
  double end = 1.0;
  double ramp = 0.5;
  /// ∫ rate over [start, end] = end − start − ramp.
  double total() const { return end - start - ramp; }
  template <class T>
  T integral(const T& t) const {
    const double tv = valueOf(t);
    if (tv <= end - ramp) return ramp * smoothStepIntegral((t - start) / ramp);
    if (tv >= end) return T(total());
    return total() - ramp * smoothStepIntegral((end - t) / ramp);
  }
};

// ---------------------------------------------------------------------------------------------
// Writing a trajectory as a formula of time.

/// The flat output of position jets (x, y, z) and a heading jet ψ (value and rate are used).
template <int N>
FlatOutput flatOutputFromJets(const Jet<N>& x, const Jet<N>& y, const Jet<N>& z,
                              const Jet<N>& psi) {
  static_assert(N >= 4, "flat outputs need derivatives up to snap (Jet<4> or higher)");
  FlatOutput f;
  const Jet<N>* c[3] = {&x, &y, &z};
  for (int i = 0; i < 3; ++i) {
    f.p[i] = c[i]->derivative(0);
    f.v[i] = c[i]->derivative(1);
    f.a[i] = c[i]->derivative(2);
    f.j[i] = c[i]->derivative(3);
    f.s[i] = c[i]->derivative(4);
  }
  f.heading = psi.derivative(0);
  f.headingRate = psi.derivative(1);
  return f;
}

/// A trajectory given by a callable f(const TimeJet& t, TimeJet& x, TimeJet& y, TimeJet& z,
/// TimeJet& psi) on [0, duration] (time is clamped before the call). The callable must not
/// allocate; it is evaluated once per evaluate().
template <class F>
class FormulaTrajectory final : public Trajectory {
 public:
  FormulaTrajectory(std::string name, double duration, F f)
      : name_(std::move(name)), duration_(duration), f_(std::move(f)) {}
  std::string name() const override { return name_; }
  double duration() const override { return duration_; }
  FlatOutput evaluate(double t) const override {
    const double tc = t > 0.0 ? (t < duration_ ? t : duration_) : 0.0;
    const TimeJet tj = TimeJet::variable(tc);
    TimeJet x, y, z, psi;
    f_(tj, x, y, z, psi);
    return flatOutputFromJets(x, y, z, psi);
  }

 private:
  std::string name_;
  double duration_;
  F f_;
};

/// Throws ConfigError if duration is negative or not finite.
void validateDuration(const std::string& name, double duration);

template <class F>
TrajectoryPtr makeFormulaTrajectory(std::string name, double duration, F f) {
  validateDuration(name, duration);
  return std::make_shared<const FormulaTrajectory<F>>(std::move(name), duration, std::move(f));
}

// ---------------------------------------------------------------------------------------------
// Built-in trajectories.

/// Loops on a vertical circle of radius r about a centre c(t): p = c + r(cos φ h(θ) + sin φ e₃),
/// h(θ) = (cos θ, sin θ, 0). The phase φ starts at −π/2 (bottom) and runs `loops` full turns
/// with peak rate `loopRate`, ramped in and out over `rampTime` (C⁴); the loop plane turns from
/// `planeAngle` by `planeTurn` and the centre rises by `climb` and comes back, both in
/// proportion to the loop progress (so they also start and stop smoothly). `hoverTime` of hover
/// before and after. Heading ψ_d = `heading` (constant): with planeTurn = π/2 the flip axis
/// turns from the body y axis (pitch flips) to the body x axis (roll flips).
class HelixFlips final : public Trajectory {
 public:
  struct Params {
    Eigen::Vector3d centre = Eigen::Vector3d(0.0, 0.0, 2.0);  ///< loop centre at the start, m
    double radius = 0.5;                                      ///< m
    double loopRate = 7.3;                                    ///< peak dφ/dt, rad/s
    int loops = 10;                                           ///< full turns of φ
    double planeAngle = 0.0;                ///< initial azimuth of the loop plane, rad
    double planeTurn = 1.5707963267948966;  ///< total turn of the plane about z, rad
    double climb = 1.0;                     ///< the centre rises by this and comes back, m
    double rampTime = 0.8;                  ///< loop-rate ramp in / out, s
    double hoverTime = 1.0;                 ///< hover before and after, s
    double heading = 0.0;                   ///< ψ_d, rad
    void validate() const;                  ///< throws ConfigError
  };
  HelixFlips();
  explicit HelixFlips(const Params& p);
  std::string name() const override { return "helix-flips"; }
  double duration() const override { return duration_; }
  FlatOutput evaluate(double t) const override;
  const Params& params() const { return p_; }

 private:
  Params p_;
  RampedPhase phase_;
  double duration_ = 0.0;
};

/// Loops on a fixed vertical circle (HelixFlips with planeTurn = 0, climb = 0). `axis` Pitch:
/// the circle lies in the vertical plane of the heading (360° pitch per loop); Roll: in the
/// plane of the body y axis (360° roll per loop). The thrust axis points straight down at the
/// top of each loop.
class VerticalCircleFlips final : public Trajectory {
 public:
  enum class Axis { Pitch, Roll };
  struct Params {
    Eigen::Vector3d centre = Eigen::Vector3d(0.0, 0.0, 2.0);
    double radius = 0.5;
    double loopRate = 7.3;
    int loops = 10;
    Axis axis = Axis::Pitch;
    double rampTime = 0.8;
    double hoverTime = 1.0;
    double heading = 0.0;
    void validate() const;
  };
  VerticalCircleFlips();
  explicit VerticalCircleFlips(const Params& p);
  std::string name() const override { return "vertical-circle-flips"; }
  double duration() const override { return loop_.duration(); }
  FlatOutput evaluate(double t) const override { return loop_.evaluate(t); }
  const Params& params() const { return p_; }

 private:
  static HelixFlips::Params loopParams(const Params& p);
  Params p_;
  HelixFlips loop_;
};

/// Horizontal circle p = c + r(cos θ, sin θ, 0), counter-clockwise, after `hoverTime` of hover:
/// the tangential acceleration ramps in over `rampTime` (C⁴) and then stays constant, so the
/// speed rises linearly to `maxSpeed` at t = hoverTime + accelTime. Then, unless
/// `brakeDeceleration` is 0, the tangential acceleration turns (C⁴, over `brakeRamp`) into a
/// constant deceleration that brings the vehicle to rest on the circle, where the trajectory
/// ends; with `brakeDeceleration = 0` it ends moving at `maxSpeed` (time is clamped: that end
/// state is held, which no vehicle can follow). Heading constant (`heading`) or along the path
/// (θ + π/2 + `heading`).
class AcceleratingCircle final : public Trajectory {
 public:
  enum class HeadingMode { Constant, AlongPath };
  struct Params {
    Eigen::Vector3d centre = Eigen::Vector3d(0.0, 0.0, 1.5);
    double radius = 1.3;             ///< m
    double maxSpeed = 5.0;           ///< m/s at the end (centripetal v²/r ≈ 19.2 m/s² ≈ 2 g)
    double accelTime = 12.0;         ///< s from rest to maxSpeed
    double rampTime = 1.0;           ///< onset of the tangential acceleration, s
    double hoverTime = 1.0;          ///< s
    double startAngle = 0.0;         ///< θ at the start, rad
    double brakeDeceleration = 2.5;  ///< m/s² after maxSpeed; 0: no braking phase
    double brakeRamp = 1.0;          ///< s, transition from acceleration to deceleration
    HeadingMode headingMode = HeadingMode::AlongPath;
    double heading = 0.0;  ///< ψ_d (Constant) or offset from the path direction, rad
    void validate() const;
  };
  AcceleratingCircle();
  explicit AcceleratingCircle(const Params& p);
  std::string name() const override { return "accelerating-circle"; }
  double duration() const override { return duration_; }
  FlatOutput evaluate(double t) const override;
  const Params& params() const { return p_; }
  /// Time at which the speed reaches maxSpeed and braking begins, s.
  double brakeStart() const { return p_.hoverTime + p_.accelTime; }
  /// The constant tangential acceleration after the ramp, m/s².
  double tangentialAcceleration() const { return alpha_; }

 private:
  Params p_;
  double alpha_ = 0.0;
  double brakeHold_ = 0.0;  // start of the final ramp-out of the deceleration
  double duration_ = 0.0;
};

/// A trajectory flown `scale` times faster: p_s(t) = p(scale·t) on [0, duration/scale], each
/// derivative of order k multiplied by scale^k (thrust and body rates then grow with scale² and
/// scale: the actuator-limit study of `ommpc compare --time-scale`). Named "<name>@<scale>".
/// ConfigError for a null base or a scale outside [0.1, 10].
class TimeScaled final : public Trajectory {
 public:
  TimeScaled(TrajectoryPtr base, double scale);
  std::string name() const override { return name_; }
  double duration() const override { return base_->duration() / scale_; }
  FlatOutput evaluate(double t) const override;
  double scale() const { return scale_; }

 private:
  TrajectoryPtr base_;
  double scale_;
  std::string name_;
};

/// Hold a point and heading for `duration`.
class Hover final : public Trajectory {
 public:
  struct Params {
    Eigen::Vector3d position = Eigen::Vector3d(0.0, 0.0, 1.0);
    double heading = 0.0;
    double duration = 5.0;
    void validate() const;
  };
  Hover();
  explicit Hover(const Params& p);
  std::string name() const override { return "hover"; }
  double duration() const override { return p_.duration; }
  FlatOutput evaluate(double t) const override;
  const Params& params() const { return p_; }

 private:
  Params p_;
};

/// Hold `position`, then from `stepTime` on hold `position + step`. Discontinuous on purpose
/// (a set-point step); all derivatives are zero.
class Step final : public Trajectory {
 public:
  struct Params {
    Eigen::Vector3d position = Eigen::Vector3d(0.0, 0.0, 1.0);
    Eigen::Vector3d step = Eigen::Vector3d(1.0, 0.0, 0.0);
    double stepTime = 1.0;
    double duration = 5.0;
    double heading = 0.0;
    void validate() const;
  };
  Step();
  explicit Step(const Params& p);
  std::string name() const override { return "step"; }
  double duration() const override { return p_.duration; }
  FlatOutput evaluate(double t) const override;
  const Params& params() const { return p_; }

 private:
  Params p_;
};

/// A smooth rest-to-rest polynomial (degree 11 in τ = t/duration): per axis
///   p(τ) = start + displacement S(τ) + bump B(τ) + wiggle W(τ),
/// B(τ) = 1024 τ⁵(1 − τ)⁵ (peak 1 at τ = ½), W(τ) = c_W τ⁵(1 − τ)⁵(2τ − 1) (peaks ±1), and
/// ψ_d = heading + headingChange S(τ). All derivatives up to the 4th vanish at both ends.
/// Defaults: a few metres in 8 s, peak speed ≈ 2.7 m/s, tilt within ≈ 13° (±30° guaranteed by
/// the tests), so an Euler-angle or attitude-command MPC can fly it too.
class Polynomial final : public Trajectory {
 public:
  struct Params {
    Eigen::Vector3d start = Eigen::Vector3d(0.0, 0.0, 1.0);
    Eigen::Vector3d displacement = Eigen::Vector3d(4.0, 2.0, 1.0);
    Eigen::Vector3d bump = Eigen::Vector3d(0.0, 1.5, 0.5);
    Eigen::Vector3d wiggle = Eigen::Vector3d(1.0, 0.0, 0.0);
    double heading = 0.0;
    double headingChange = 1.5707963267948966;
    double duration = 8.0;
    void validate() const;
  };
  Polynomial();
  explicit Polynomial(const Params& p);
  std::string name() const override { return "polynomial"; }
  double duration() const override { return p_.duration; }
  FlatOutput evaluate(double t) const override;
  const Params& params() const { return p_; }

 private:
  Params p_;
};

/// The names makeLibraryTrajectory accepts, in a fixed order.
std::vector<std::string> libraryNames();
/// The built-in trajectory `name` with its default parameters; unknown names throw
/// ConfigError listing the valid ones.
TrajectoryPtr makeLibraryTrajectory(const std::string& name);

}  // namespace ommpc::reference
