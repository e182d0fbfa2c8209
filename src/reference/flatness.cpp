#include "ommpc/reference/flatness.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "../util/text.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/manifold/so3.hpp"

namespace ommpc::reference {

namespace {
using detail::formatNumber;

// Quintic smoothstep 6x⁵ − 15x⁴ + 10x³ on [0, 1] (C² at both ends) and its derivative.
double smooth5(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}
double smooth5Derivative(double x) {
  if (x <= 0.0 || x >= 1.0) return 0.0;
  const double y = x * (1.0 - x);
  return 30.0 * y * y;
}

// J_r⁻¹(u) v truncated after the second commutator (enough for a 4th-order RKMK method).
Eigen::Vector3d dexpInv(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  const Eigen::Vector3d uv = u.cross(v);
  return v + 0.5 * uv + (1.0 / 12.0) * u.cross(uv);
}

// Thrust magnitude below which the thrust axis is undefined (checked at construction; sample()
// falls back to the current axis).
double thrustFloor(double gravity) {
  return 1e-6 * gravity;
}

}  // namespace

void QuadrotorReference::Options::validate() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("QuadrotorReference::Options: " + what);
  };
  require(std::isfinite(tableDt) && tableDt > 0.0 && tableDt <= 1.0,
          "tableDt must lie in (0, 1] s (got " + formatNumber(tableDt) + ")");
  require(substeps >= 1 && substeps <= 1000,
          "substeps must lie in [1, 1000] (got " + std::to_string(substeps) + ")");
  require(std::isfinite(headingGain) && headingGain >= 0.0,
          "headingGain must be finite and >= 0 (got " + formatNumber(headingGain) + ")");
  require(std::isfinite(eulerBlendLow) && std::isfinite(eulerBlendHigh) &&
              std::isfinite(twistBlendLow) && std::isfinite(twistBlendHigh) &&
              twistBlendLow > -1.0 && twistBlendLow < twistBlendHigh &&
              twistBlendHigh <= eulerBlendLow && eulerBlendLow > 0.0 &&
              eulerBlendLow < eulerBlendHigh && eulerBlendHigh <= 1.0,
          "need -1 < twistBlendLow < twistBlendHigh <= eulerBlendLow < eulerBlendHigh <= 1 and "
          "eulerBlendLow > 0 (got " +
              formatNumber(twistBlendLow) + ", " + formatNumber(twistBlendHigh) + ", " +
              formatNumber(eulerBlendLow) + ", " + formatNumber(eulerBlendHigh) + ")");
}

double QuadrotorReference::heading(const Eigen::Matrix3d& R) {
  return std::atan2(R(1, 0), R(0, 0));
}

FlatOutput QuadrotorReference::effective(const FlatOutput& f) const {
  if (!hasDrag_) return f;
  FlatOutput e = f;
  e.a = f.a + drag_ * f.v;
  e.j = f.j + drag_ * f.a;
  e.s = f.s + drag_ * f.j;
  return e;
}

QuadrotorReference::Kin QuadrotorReference::kinematics(const FlatOutput& f,
                                                       const Eigen::Vector3d& zFallback) const {
  Kin k;
  const FlatOutput e = effective(f);
  const Eigen::Vector3d t = e.a - g_;
  const double n = t.norm();
  k.c = n;
  k.aT = n;
  if (!(n > thrustFloor(model_.params().gravity))) {
    k.z = zFallback;
    k.zdot.setZero();
    return k;
  }
  const Eigen::Vector3d zh = t / n;
  k.z = s_ * zh;
  k.zdot = (s_ / n) * (e.j - zh * zh.dot(e.j));
  if (hasDrag_) k.aT = n + dragZ_ * zh.dot(f.v);  // a_T = c + (d_z − d)(ẑ·v)
  return k;
}

double QuadrotorReference::twistHeading(const Eigen::Quaterniond& q) {
  return 2.0 * std::atan2(q.z(), q.w());
}

double QuadrotorReference::yawRate(const Eigen::Quaterniond& q, const Eigen::Matrix3d& R, double wx,
                                   double wy, const FlatOutput& f) const {
  // ω_z = w_T [w_E ω_z^E + (1 − w_E) ω_z^T], see the header.
  const double c = R(2, 2);
  if (!(c > opt_.twistBlendLow)) return 0.0;
  const double wT = smooth5((c - opt_.twistBlendLow) / (opt_.twistBlendHigh - opt_.twistBlendLow));
  const double wE =
      c > opt_.eulerBlendLow
          ? smooth5((c - opt_.eulerBlendLow) / (opt_.eulerBlendHigh - opt_.eulerBlendLow))
          : 0.0;
  double wzE = 0.0, wzT = 0.0;
  if (wE > 0.0) {
    const double rho2 = R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0);
    const double e = f.heading - std::atan2(R(1, 0), R(0, 0));
    wzE = (rho2 * (f.headingRate + opt_.headingGain * std::sin(e)) - R(2, 1) * wy) / c;
  }
  if (wE < 1.0) {
    const double D = q.w() * q.w() + q.z() * q.z();
    const double N = wx * (q.z() * q.x() - q.w() * q.y()) + wy * (q.w() * q.x() + q.z() * q.y());
    const double e = f.heading - twistHeading(q);
    wzT = f.headingRate + opt_.headingGain * std::sin(e) - N / D;
  }
  return wT * (wE * wzE + (1.0 - wE) * wzT);
}

double QuadrotorReference::yawAcceleration(const Eigen::Quaterniond& q, const Eigen::Matrix3d& R,
                                           const Eigen::Vector3d& w, double wxd, double wyd,
                                           double cd, const FlatOutput& f, double psiDdot) const {
  const double c = R(2, 2);
  if (!(c > opt_.twistBlendLow)) return 0.0;
  const double k = opt_.headingGain;
  const double spanT = opt_.twistBlendHigh - opt_.twistBlendLow;
  const double spanE = opt_.eulerBlendHigh - opt_.eulerBlendLow;
  const double xT = (c - opt_.twistBlendLow) / spanT;
  const double xE = (c - opt_.eulerBlendLow) / spanE;
  const double wT = smooth5(xT), wTd = smooth5Derivative(xT) * cd / spanT;
  const double wE = c > opt_.eulerBlendLow ? smooth5(xE) : 0.0;
  const double wEd = c > opt_.eulerBlendLow ? smooth5Derivative(xE) * cd / spanE : 0.0;

  double wzE = 0.0, wzEd = 0.0, wzT = 0.0, wzTd = 0.0;
  if (wE > 0.0 || wEd != 0.0) {
    // Euler yaw: ω_z^E = (ρ² τ − y_b,z ω_y)/c with τ = ψ̇_d + k sin(ψ_d − ψ_E).
    const Eigen::Vector3d X = R.col(0), Y = R.col(1), Z = R.col(2);
    const Eigen::Vector3d Xd = w.z() * Y - w.y() * Z;
    const Eigen::Vector3d Yd = -w.z() * X + w.x() * Z;
    const double rho2 = X.x() * X.x() + X.y() * X.y();
    const double rho2d = 2.0 * (X.x() * Xd.x() + X.y() * Xd.y());
    const double psi = std::atan2(X.y(), X.x());
    const double psid = (X.x() * Xd.y() - X.y() * Xd.x()) / rho2;
    const double e = f.heading - psi, ed = f.headingRate - psid;
    const double tau = f.headingRate + k * std::sin(e);
    const double taud = psiDdot + k * std::cos(e) * ed;
    const double n = rho2 * tau - Y.z() * w.y();
    const double nd = rho2d * tau + rho2 * taud - Yd.z() * w.y() - Y.z() * wyd;
    wzE = n / c;
    wzEd = nd / c - n * cd / (c * c);
  }
  if (wE < 1.0) {
    // Twist yaw: ω_z^T = τ − N/D, with q̇ = ½ q ⊗ (0, ω).
    const double qw = q.w(), qx = q.x(), qy = q.y(), qz = q.z();
    const double dw = -0.5 * (qx * w.x() + qy * w.y() + qz * w.z());
    const double dx = 0.5 * (qw * w.x() + qy * w.z() - qz * w.y());
    const double dy = 0.5 * (qw * w.y() + qz * w.x() - qx * w.z());
    const double dz = 0.5 * (qw * w.z() + qx * w.y() - qy * w.x());
    const double A = qz * qx - qw * qy, B = qw * qx + qz * qy;
    const double Ad = dz * qx + qz * dx - dw * qy - qw * dy;
    const double Bd = dw * qx + qw * dx + dz * qy + qz * dy;
    const double N = w.x() * A + w.y() * B;
    const double Nd = wxd * A + w.x() * Ad + wyd * B + w.y() * Bd;
    const double D = qw * qw + qz * qz;
    const double Dd = 2.0 * (qw * dw + qz * dz);
    const double psiT = twistHeading(q);
    const double psiTd = w.z() + N / D;
    const double e = f.heading - psiT, ed = f.headingRate - psiTd;
    wzT = f.headingRate + k * std::sin(e) - N / D;
    wzTd = psiDdot + k * std::cos(e) * ed - (Nd * D - N * Dd) / (D * D);
  }
  const double mix = wE * wzE + (1.0 - wE) * wzT;
  const double mixd = wEd * (wzE - wzT) + wE * wzEd + (1.0 - wE) * wzTd;
  return wTd * mix + wT * mixd;
}

Eigen::Vector3d QuadrotorReference::bodyRate(const Eigen::Quaterniond& q, const Eigen::Matrix3d& R,
                                             const Kin& k, const FlatOutput& f) const {
  Eigen::Vector3d w;
  w.x() = -R.col(1).dot(k.zdot);
  w.y() = R.col(0).dot(k.zdot);
  w.z() = yawRate(q, R, w.x(), w.y(), f);
  return w;
}

Eigen::Quaterniond QuadrotorReference::projectOnto(const Eigen::Quaterniond& q,
                                                   const Eigen::Vector3d& z) {
  // Minimal world rotation taking a = q e₃ to z: quaternion (1 + a·z, a × z), normalized.
  // Only used for the tiny integration drift (a·z ≈ 1); guarded for a·z ≤ −1 + ε anyway.
  const Eigen::Vector3d a = q * Eigen::Vector3d::UnitZ();
  const double w = 1.0 + a.dot(z);
  if (!(w > 1e-9)) return q;
  const Eigen::Vector3d v = a.cross(z);
  Eigen::Quaterniond r(w, v.x(), v.y(), v.z());
  r.normalize();
  Eigen::Quaterniond out = r * q;
  out.normalize();
  return out;
}

Eigen::Quaterniond QuadrotorReference::rkStep(const Eigen::Quaterniond& q,
                                              const Eigen::Vector3d& w0, const FlatOutput& fm,
                                              const FlatOutput& f1, double h) const {
  // RKMK4 for Ṙ = R⌊ω(t, R)⌋: R(t + τ) = R Exp(u(τ)), u̇ = J_r⁻¹(u) ω; w0 = ω at the start.
  auto rate = [&](const Eigen::Vector3d& u, const FlatOutput& f) {
    Eigen::Quaterniond qs = q * so3::expQuaternion(u);
    qs.normalize();
    const Eigen::Matrix3d R = qs.toRotationMatrix();
    return dexpInv(u, bodyRate(qs, R, kinematics(f, R.col(2)), f));
  };
  const Eigen::Vector3d& k1 = w0;
  const Eigen::Vector3d k2 = rate((0.5 * h) * k1, fm);
  const Eigen::Vector3d k3 = rate((0.5 * h) * k2, fm);
  const Eigen::Vector3d k4 = rate(h * k3, f1);
  const Eigen::Vector3d step = (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  Eigen::Quaterniond out = q * so3::expQuaternion(step);
  out.normalize();
  return out;
}

void QuadrotorReference::checkThrust(double t, double c, double aT) const {
  const auto& p = model_.params();
  auto where = [&] {
    return "QuadrotorReference: trajectory '" + traj_->name() + "' at t = " + formatNumber(t) +
           " s: ";
  };
  if (!(c >= thrustFloor(p.gravity))) {
    throw DomainError(where() + "thrust a_T = " + formatNumber(aT) +
                      " m/s^2 is (nearly) zero (free fall): the attitude is undefined");
  }
  if (!std::isfinite(aT) || aT < thrustFloor(p.gravity)) {
    throw DomainError(where() + "thrust a_T = " + formatNumber(aT) +
                      " m/s^2 (with the drag along the thrust axis) is not positive");
  }
  if (!opt_.checkLimits) return;
  if (aT < p.thrustMin) {
    throw DomainError(where() + "thrust a_T = " + formatNumber(aT) +
                      " m/s^2 is below thrustMin = " + formatNumber(p.thrustMin) +
                      " m/s^2 (free fall / low thrust)");
  }
  if (aT > p.thrustMax) {
    throw DomainError(where() + "thrust a_T = " + formatNumber(aT) +
                      " m/s^2 exceeds thrustMax = " + formatNumber(p.thrustMax) + " m/s^2");
  }
}

void QuadrotorReference::checkRates(double t, const Eigen::Vector3d& w) const {
  if (!w.allFinite()) {
    throw NonFiniteError("QuadrotorReference: trajectory '" + traj_->name() +
                         "' at t = " + formatNumber(t) + " s: non-finite body rate");
  }
  if (!opt_.checkLimits) return;
  const double rmax = model_.params().rateMax;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(w[i]) > rmax) {
      static const char* axis[] = {"x", "y", "z"};
      throw DomainError("QuadrotorReference: trajectory '" + traj_->name() +
                        "' at t = " + formatNumber(t) + " s: body rate |omega_" + axis[i] +
                        "| = " + formatNumber(std::abs(w[i])) +
                        " rad/s exceeds rateMax = " + formatNumber(rmax) + " rad/s");
    }
  }
}

namespace {
void checkFinite(const FlatOutput& f, double t, const std::string& name) {
  const bool ok = f.p.allFinite() && f.v.allFinite() && f.a.allFinite() && f.j.allFinite() &&
                  f.s.allFinite() && std::isfinite(f.heading) && std::isfinite(f.headingRate);
  if (!ok) {
    throw NonFiniteError("QuadrotorReference: trajectory '" + name +
                         "' returns a non-finite flat output at t = " + formatNumber(t) + " s");
  }
}
}  // namespace

double QuadrotorReference::clampTime(double t) const {
  if (!(t > 0.0)) return 0.0;  // also maps NaN to 0
  return std::min(t, duration_);
}

QuadrotorReference::QuadrotorReference(TrajectoryPtr trajectory, const models::Quadrotor& model)
    : QuadrotorReference(std::move(trajectory), model, Options{}) {}

QuadrotorReference::QuadrotorReference(TrajectoryPtr trajectory, const models::Quadrotor& model,
                                       const Options& options)
    : traj_(std::move(trajectory)), model_(model), opt_(options) {
  if (!traj_) throw ConfigError("QuadrotorReference: the trajectory is null");
  opt_.validate();
  g_ = model_.gravityVector();
  s_ = model_.thrustSign();
  {
    const Eigen::Vector3d& D = model_.drag();
    if (D.x() != D.y()) {
      throw ConfigError(
          "QuadrotorReference: the drag-aware flatness needs d_x == d_y (got drag = [" +
          formatNumber(D.x()) + ", " + formatNumber(D.y()) + ", " + formatNumber(D.z()) + "])");
    }
    hasDrag_ = model_.hasDrag();
    drag_ = D.x();
    dragZ_ = D.z() - D.x();
  }
  duration_ = traj_->duration();
  if (!std::isfinite(duration_) || duration_ < 0.0) {
    throw ConfigError("QuadrotorReference: trajectory '" + traj_->name() +
                      "' has an invalid duration " + formatNumber(duration_));
  }
  const double n = std::max(1.0, std::ceil(duration_ / opt_.tableDt - 1e-9)) * opt_.substeps;
  if (n > 1e7) {
    throw ConfigError("trajectory '" + traj_->name() + "' lasts " + formatNumber(duration_) +
                      " s: its attitude reference would need more than 1e7 integration nodes (" +
                      formatNumber(opt_.tableDt) + " s apart, " + std::to_string(opt_.substeps) +
                      " substeps); shorten the trajectory");
  }
  intervals_ = duration_ > 0.0 ? static_cast<int>(n) : 0;
  dt_ = intervals_ > 0 ? duration_ / intervals_ : 0.0;

  // R(0): z_b(0) and the body x axis in the vertical plane of heading ψ_d(0).
  const FlatOutput f0 = traj_->evaluate(0.0);
  checkFinite(f0, 0.0, traj_->name());
  const Kin k0 = kinematics(f0, Eigen::Vector3d::UnitZ());
  checkThrust(0.0, k0.c, k0.aT);
  const Eigen::Vector3d Z = k0.z;
  const Eigen::Vector3d hdir(std::cos(f0.heading), std::sin(f0.heading), 0.0);
  const Eigen::Vector3d yc = Eigen::Vector3d::UnitZ().cross(hdir);
  Eigen::Vector3d X = yc.cross(Z);
  if (X.norm() < 1e-6) {
    X = hdir - hdir.dot(Z) * Z;  // thrust axis along ±y_c: then hdir ⊥ Z
  }
  X.normalize();
  if (Z.z() < 0.0) X = -X;
  Eigen::Matrix3d R0;
  R0.col(0) = X;
  R0.col(1) = Z.cross(X);
  R0.col(2) = Z;
  Eigen::Quaterniond q(R0);
  q.normalize();

  // The table holds every integration node t_k = k dt_ (dt_ = tableDt/substeps, rounded so
  // that the nodes divide [0, T]) with R (projected) and ω there; it is built of full RK steps
  // and a sample makes one partial step from the node at or before t, so R(t) is a smooth
  // function of t between nodes and continuous at them. The checks run at every node and
  // every step midpoint.
  table_.resize(static_cast<std::size_t>(intervals_) + 1);
  Eigen::Vector3d w = bodyRate(q, R0, k0, f0);
  checkRates(0.0, w);
  table_[0] = Node{q, w};
  FlatOutput fa = f0;
  for (int k = 0; k < intervals_; ++k) {
    const double ta = k * dt_;
    const double tb = k + 1 == intervals_ ? duration_ : (k + 1) * dt_;
    const double tm = 0.5 * (ta + tb);
    const FlatOutput fm = traj_->evaluate(tm);
    const FlatOutput fb = traj_->evaluate(tb);
    checkFinite(fm, tm, traj_->name());
    checkFinite(fb, tb, traj_->name());
    // A thrust vector a − g (a + d v − g with drag) that reverses between nodes has passed
    // through zero.
    const Eigen::Vector3d va = effective(fa).a - g_, vm = effective(fm).a - g_,
                          vb = effective(fb).a - g_;
    if (!(va.dot(vm) > 0.0) || !(vm.dot(vb) > 0.0)) {
      throw DomainError("QuadrotorReference: trajectory '" + traj_->name() +
                        "': the thrust vector a - g reverses between t = " + formatNumber(ta) +
                        " s and t = " + formatNumber(tb) +
                        " s: it passes through zero (free fall), the attitude is undefined");
    }
    const Kin km = kinematics(fm, Eigen::Vector3d::UnitZ()),
              kbc = kinematics(fb, Eigen::Vector3d::UnitZ());
    checkThrust(tm, km.c, km.aT);
    checkThrust(tb, kbc.c, kbc.aT);
    q = rkStep(q, w, fm, fb, tb - ta);
    const Kin kb = kinematics(fb, q * Eigen::Vector3d::UnitZ());
    q = projectOnto(q, kb.z);
    const Eigen::Matrix3d Rb = q.toRotationMatrix();
    w = bodyRate(q, Rb, kb, fb);
    checkRates(tb, w);
    table_[static_cast<std::size_t>(k) + 1] = Node{q, w};
    fa = fb;
  }
}

Eigen::Quaterniond QuadrotorReference::attitudeAt(double t, FlatOutput& f) const {
  int k = intervals_ > 0 ? static_cast<int>(std::floor(t / dt_)) : 0;
  k = std::clamp(k, 0, std::max(0, intervals_ - 1));
  if (t >= duration_) k = intervals_;  // the end point itself
  const double tk = k == intervals_ ? duration_ : k * dt_;
  const Node& node = table_[static_cast<std::size_t>(k)];
  f = traj_->evaluate(t);
  if (!(t > tk)) return node.q;
  const FlatOutput fm = traj_->evaluate(0.5 * (tk + t));
  const Eigen::Quaterniond q = rkStep(node.q, node.w, fm, f, t - tk);
  return projectOnto(q, kinematics(f, q * Eigen::Vector3d::UnitZ()).z);
}

void QuadrotorReference::sample(double t, Point& x, Input& u) const {
  t = clampTime(t);
  FlatOutput f;
  const Eigen::Quaterniond q = attitudeAt(t, f);
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Kin k = kinematics(f, R.col(2));
  x.get<"p">() = f.p;
  x.get<"v">() = f.v;
  x.get<"R">() = Rotation::fromUnitQuaternionUnchecked(q);
  u[0] = k.aT;
  u.tail<3>() = bodyRate(q, R, k, f);
}

QuadrotorReference::Full QuadrotorReference::sampleFull(double t) const {
  t = clampTime(t);
  Full out;
  FlatOutput& f = out.flat;
  const Eigen::Quaterniond q = attitudeAt(t, f);
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Kin k = kinematics(f, R.col(2));
  const Eigen::Vector3d w = bodyRate(q, R, k, f);
  out.x.get<"p">() = f.p;
  out.x.get<"v">() = f.v;
  out.x.get<"R">() = Rotation::fromUnitQuaternionUnchecked(q);
  out.u[0] = k.aT;
  out.u.tail<3>() = w;

  // z̈_b from the snap: ẑ = t/n, ẑ' = (j − ẑ ṅ)/n, ẑ'' = (s − 2ẑ' ṅ − ẑ n̈)/n, with the
  // effective a + d v, j + d a, s + d j under drag; ȧ_T = ṅ + (d_z − d)(ẑ'·v + ẑ·a).
  Eigen::Vector3d zdd = Eigen::Vector3d::Zero();
  out.thrustRate = 0.0;
  if (k.c > thrustFloor(model_.params().gravity)) {
    const FlatOutput e = effective(f);
    const double n = k.c;
    const Eigen::Vector3d zh = (e.a - g_) / n;
    const double nd = zh.dot(e.j);
    const Eigen::Vector3d zhd = (e.j - zh * nd) / n;
    const double ndd = zhd.dot(e.j) + zh.dot(e.s);
    zdd = (s_ / n) * (e.s - 2.0 * nd * zhd - ndd * zh);
    out.thrustRate = (e.a - g_).dot(e.j) / n;  // ṅ = ẑ·ĵ (this order: the drag-free numbers)
    if (hasDrag_) out.thrustRate += dragZ_ * (zhd.dot(f.v) + zh.dot(f.a));
  }
  Eigen::Vector3d wd;
  wd.x() = w.z() * w.y() - R.col(1).dot(zdd);
  wd.y() = -w.z() * w.x() + R.col(0).dot(zdd);
  wd.z() = 0.0;
  if (R(2, 2) > opt_.twistBlendLow) {
    // ψ̈_d is not part of the flat output: central difference of ψ̇_d inside [0, T].
    const double hd = 1e-4;
    const double ta = std::max(0.0, t - hd), tb = std::min(duration_, t + hd);
    const double psiDdot =
        tb > ta ? (traj_->evaluate(tb).headingRate - traj_->evaluate(ta).headingRate) / (tb - ta)
                : 0.0;
    wd.z() = yawAcceleration(q, R, w, wd.x(), wd.y(), k.zdot.z(), f, psiDdot);
  }
  out.omegaDot = wd;
  return out;
}

}  // namespace ommpc::reference
