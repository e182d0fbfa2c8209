#include "ommpc/control/geometric.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "ommpc/errors.hpp"

namespace ommpc::control {

namespace {

void requirePositive(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0.0)) {
    std::ostringstream msg;
    msg << "GeometricController::Params::" << name << " must be positive and finite (got " << v
        << ")";
    throw ConfigError(msg.str());
  }
}

void requireNonNegative(double v, const char* name) {
  if (!(std::isfinite(v) && v >= 0.0)) {
    std::ostringstream msg;
    msg << "GeometricController::Params::" << name << " must be non-negative and finite (got " << v
        << ")";
    throw ConfigError(msg.str());
  }
}

// Failure strings short enough for the small-string buffer (no allocation in step()).
constexpr const char* kHeadingSingular = "b1d \u2225 b3c";
constexpr const char* kZeroForce = "F_d = 0";

}  // namespace

Eigen::Vector3d geometricAttitudeError(const Eigen::Matrix3d& Rc, const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d E = Rc.transpose() * R;
  // ½ vee(E − Eᵀ) with vee(W) = (W₂₁, W₀₂, W₁₀).
  return 0.5 * Eigen::Vector3d(E(2, 1) - E(1, 2), E(0, 2) - E(2, 0), E(1, 0) - E(0, 1));
}

void GeometricController::Params::validate() const {
  requirePositive(positionGain, "positionGain");
  requirePositive(velocityGain, "velocityGain");
  requireNonNegative(integralGain, "integralGain");
  requireNonNegative(integralLimit, "integralLimit");
  requirePositive(attitudeGain, "attitudeGain");
  requireNonNegative(thrustMin, "thrustMin");
  requirePositive(thrustMax, "thrustMax");
  if (!(thrustMin < thrustMax)) {
    std::ostringstream msg;
    msg << "GeometricController::Params::thrustMin (" << thrustMin << ") must be below thrustMax ("
        << thrustMax << ")";
    throw ConfigError(msg.str());
  }
  requirePositive(rateMax, "rateMax");
  requirePositive(period, "period");
  requireNonNegative(feedbackCutoff, "feedbackCutoff");
  requireNonNegative(leadFraction, "leadFraction");
  if (leadFraction > 2.0) {
    std::ostringstream msg;
    msg << "GeometricController::Params::leadFraction must lie in [0, 2] (got " << leadFraction
        << ")";
    throw ConfigError(msg.str());
  }
  if (heading != HeadingMode::Reference && heading != HeadingMode::Paper) {
    throw ConfigError("GeometricController::Params::heading is not a HeadingMode");
  }
  if (angularVelocity != AngularVelocity::Reference &&
      angularVelocity != AngularVelocity::Differentiated) {
    throw ConfigError("GeometricController::Params::angularVelocity is not an AngularVelocity");
  }
  if (!(singularityTolerance > 0.0 && singularityTolerance <= 0.5)) {
    std::ostringstream msg;
    msg << "GeometricController::Params::singularityTolerance must lie in (0, 0.5] (got "
        << singularityTolerance << ")";
    throw ConfigError(msg.str());
  }
}

GeometricController::GeometricController(const Params& params) : params_(params) {
  params_.validate();
  feedbackAlpha_ =
      params_.feedbackCutoff > 0.0
          ? 1.0 - std::exp(-2.0 * std::numbers::pi * params_.feedbackCutoff * params_.period)
          : 1.0;
}

GeometricController::GeometricController() : GeometricController(Params{}) {}

void GeometricController::reset() {
  Rc_.setIdentity();
  eR_.setZero();
  integral_.setZero();
  feedback_.setZero();
  haveFeedback_ = false;
  haveRc_ = false;
  lastSingular_ = false;
  singularSteps_ = 0;
}

ControlOutput GeometricController::step(double t, const models::Quadrotor::Point& x,
                                        const reference::QuadrotorReference& ref) {
  if (!std::isfinite(t)) throw NonFiniteError("GeometricController::step: time is not finite");
  const Eigen::Vector3d& p = x.get<"p">();
  const Eigen::Vector3d& v = x.get<"v">();
  detail::requireFinite(p, "GeometricController::step: position");
  detail::requireFinite(v, "GeometricController::step: velocity");
  detail::requireFinite(x.get<"R">().quaternion().coeffs(), "GeometricController::step: attitude");

  const reference::QuadrotorReference::Full r = ref.sampleFull(t);
  const models::Quadrotor& model = ref.model();
  const Eigen::Vector3d g = model.gravityVector();
  const double s = model.thrustSign();
  const double tau = params_.leadFraction * params_.period;
  const double tol = params_.singularityTolerance;

  const Eigen::Matrix3d R = x.get<"R">().matrix();
  const Eigen::Matrix3d Rd = r.x.get<"R">().matrix();
  ControlOutput out;

  // ---- position loop: the desired (mass-normalized) force A = F_d / m
  const Eigen::Vector3d ep = p - r.x.get<"p">();
  const Eigen::Vector3d ev = v - r.x.get<"v">();
  const Eigen::Vector3d fbRaw =
      -params_.positionGain * ep - params_.velocityGain * ev - params_.integralGain * integral_;
  if (params_.feedbackCutoff > 0.0 && haveFeedback_) {
    feedback_ += feedbackAlpha_ * (fbRaw - feedback_);
  } else {
    feedback_ = fbRaw;
  }
  haveFeedback_ = true;
  Eigen::Vector3d A = feedback_ + r.flat.a - g;
  // Rotor drag of the reference's model (Faessler et al. 2018): the desired force cancels the
  // reference's drag, A += R^d D R^dᵀ v^d (a − g + d v^d + (d_z − d) z^d (z^d·v^d): the
  // reference's own thrust vector), and its rate (for the thrust lead and Ȧ) is
  // R^d (ω^d × D b + D ḃ), b = R^dᵀ v^d, ḃ = R^dᵀ a^d − ω^d × b.
  Eigen::Vector3d dragDot = Eigen::Vector3d::Zero();
  if (model.hasDrag()) {
    const Eigen::Vector3d& D = model.drag();
    const Eigen::Vector3d wd = r.u.tail<3>();
    const Eigen::Vector3d b = Rd.transpose() * r.flat.v;
    const Eigen::Vector3d bdot = Rd.transpose() * r.flat.a - wd.cross(b);
    A += Rd * D.cwiseProduct(b);
    dragDot = Rd * (wd.cross(D.cwiseProduct(b)) + D.cwiseProduct(bdot));
  }

  // ---- commanded thrust axis b₃c = s A / |A|
  Eigen::Vector3d b3c;
  const double nA = A.norm();
  const bool zeroForce = !(nA > 1e-6 * g.norm());
  if (!zeroForce) {
    b3c = (s / nA) * A;
  } else {
    b3c = haveRc_ ? Eigen::Vector3d(Rc_.col(2)) : Eigen::Vector3d(Rd.col(2));
    out.ok = false;
    out.failure = kZeroForce;
  }

  // ---- heading: b₂c = b₃c × b₁d / |b₃c × b₁d|, b₁c = b₂c × b₃c (with the fallbacks)
  Eigen::Vector3d b1d;
  if (params_.heading == HeadingMode::Paper) {
    b1d = Eigen::Vector3d(std::cos(r.flat.heading), std::sin(r.flat.heading), 0.0);
  } else {
    b1d = Rd.col(0);
  }
  Eigen::Vector3d b2c = b3c.cross(b1d);
  double n2 = b2c.norm();
  lastSingular_ = !(n2 >= tol);
  if (lastSingular_) {
    ++singularSteps_;
    out.ok = false;
    out.failure = kHeadingSingular;
    bool done = false;
    if (haveRc_) {  // the previous R_c's b₁, projected on the plane ⊥ b₃c
      b2c = b3c.cross(Rc_.col(0));
      n2 = b2c.norm();
      done = n2 >= tol;
    }
    if (!done) {  // R^d's y axis: b₁c = y^d × b₃c (y^d ⊥ x^d, so usable when b₃c ∥ x^d)
      const Eigen::Vector3d b1 = Eigen::Vector3d(Rd.col(1)).cross(b3c);
      const double n1 = b1.norm();
      if (n1 >= tol) {
        b2c = b3c.cross(b1 / n1);
      } else {
        b2c = b3c.unitOrthogonal();
      }
      n2 = b2c.norm();
    }
  }
  b2c /= n2;
  const Eigen::Vector3d b1c = b2c.cross(b3c);
  Rc_.col(0) = b1c;
  Rc_.col(1) = b2c;
  Rc_.col(2) = b3c;
  haveRc_ = true;

  // ---- thrust: F_d (advanced by τ with the jerk) projected on the current body axis
  const double aTraw = model.hasDrag() ? (A + tau * (r.flat.j + dragDot)).dot(s * R.col(2))
                                       : (A + tau * r.flat.j).dot(s * R.col(2));
  const double aT = std::clamp(aTraw, params_.thrustMin, params_.thrustMax);

  // ---- desired angular velocity (world frame) R_c ω_c, advanced by τ with R^d ω̇^d
  Eigen::Vector3d wc = Rd * (r.u.tail<3>() + tau * r.omegaDot);
  if (params_.angularVelocity == AngularVelocity::Differentiated && !zeroForce) {
    // Ȧ with the model's acceleration v̇ = g + s a_T R e₃ for the thrust at t (no lead, no
    // differentiated measurement); ḃ₃c = s (I − ÂÂᵀ) Ȧ / |A|; the tilt rate b₃c × ḃ₃c
    // replaces the reference's, the rate about b₃c stays the reference's.
    const double aTnow = std::clamp(A.dot(s * R.col(2)), params_.thrustMin, params_.thrustMax);
    Eigen::Vector3d accel = g + (s * aTnow) * R.col(2);
    if (model.hasDrag()) accel += model.dragAcceleration(R, v);
    Eigen::Vector3d Adot = -params_.positionGain * ev - params_.velocityGain * (accel - r.flat.a) -
                           params_.integralGain * ep + r.flat.j;
    if (model.hasDrag()) Adot += dragDot;
    const Eigen::Vector3d Ahat = A / nA;
    const Eigen::Vector3d b3dot = (s / nA) * (Adot - Ahat.dot(Adot) * Ahat);
    const Eigen::Vector3d lead = tau * (Rd * r.omegaDot);
    wc = b3c.cross(b3dot) + (lead - b3c.dot(lead) * b3c) + b3c.dot(wc) * b3c;
  }

  // ---- attitude loop at the rate level: ω = Rᵀ R_c ω_c − k_R e_R
  eR_ = geometricAttitudeError(Rc_, R);
  Eigen::Vector3d w = R.transpose() * wc - params_.attitudeGain * eR_;
  for (int i = 0; i < 3; ++i) w[i] = std::clamp(w[i], -params_.rateMax, params_.rateMax);

  // ---- integral (frozen while the thrust saturates)
  if (params_.integralGain > 0.0 && aTraw > params_.thrustMin && aTraw < params_.thrustMax) {
    integral_ += params_.period * ep;
    const double L = params_.integralLimit;
    for (int i = 0; i < 3; ++i) integral_[i] = std::clamp(integral_[i], -L, L);
  }

  out.u[0] = aT;
  out.u.tail<3>() = w;
  return out;
}

QuadrotorControllerPtr makeGeometricController(const GeometricController::Params& params) {
  return std::make_unique<GeometricController>(params);
}

}  // namespace ommpc::control
