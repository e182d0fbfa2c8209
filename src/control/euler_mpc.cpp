#include "ommpc/control/euler_mpc.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "ommpc/errors.hpp"
#include "ommpc/mpc/controller.hpp"

namespace ommpc::control {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kDeg = 180.0 / kPi;

// x shifted by a multiple of 2π into [−π, π].
double wrapPi(double x) {
  return std::remainder(x, kTwoPi);
}

// The member of the family of `c` (2π shifts per angle) nearest `near`.
Eigen::Vector3d shiftNear(const Eigen::Vector3d& c, const Eigen::Vector3d& near) {
  return Eigen::Vector3d(near[0] + wrapPi(c[0] - near[0]), near[1] + wrapPi(c[1] - near[1]),
                         near[2] + wrapPi(c[2] - near[2]));
}

// Principal pitch of R in degrees, for messages.
double pitchDeg(const Eigen::Matrix3d& R) {
  return std::atan2(-R(2, 0), eulerCosPitch(R)) * kDeg;
}

}  // namespace

// ---- Euler angles -------------------------------------------------------------------------

Eigen::Matrix3d eulerToRotation(const Eigen::Vector3d& eta) {
  return drag::zyx<double>(eta[0], eta[1], eta[2]);
}

double eulerCosPitch(const Eigen::Matrix3d& R) {
  return std::hypot(R(0, 0), R(1, 0));
}

Eigen::Vector3d eulerFromRotation(const Eigen::Matrix3d& R) {
  const double c = eulerCosPitch(R);
  const double theta = std::atan2(-R(2, 0), c);
  if (c < 1e-12) {
    // Gimbal lock: only φ − ψ (θ = +90°) or φ + ψ (θ = −90°) is defined; put it all in φ.
    // With ψ = 0: R₀₁ = sθ sφ, R₁₁ = cφ.
    const double s = R(2, 0) <= 0.0 ? 1.0 : -1.0;
    return Eigen::Vector3d(std::atan2(s * R(0, 1), R(1, 1)), theta, 0.0);
  }
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), theta, std::atan2(R(1, 0), R(0, 0)));
}

Eigen::Vector3d eulerNearest(const Eigen::Vector3d& eta, const Eigen::Vector3d& near) {
  const Eigen::Vector3d a = shiftNear(eta, near);
  const Eigen::Vector3d b =
      shiftNear(Eigen::Vector3d(eta[0] + kPi, kPi - eta[1], eta[2] + kPi), near);
  return (a - near).squaredNorm() <= (b - near).squaredNorm() ? a : b;
}

Eigen::Matrix3d eulerRateMatrix(const Eigen::Vector3d& eta) {
  const double sf = std::sin(eta[0]), cf = std::cos(eta[0]);
  const double ic = 1.0 / std::cos(eta[1]);
  const double tt = std::sin(eta[1]) * ic;
  Eigen::Matrix3d W;
  W << 1.0, sf * tt, cf * tt,  //
      0.0, cf, -sf,            //
      0.0, sf * ic, cf * ic;
  return W;
}

Eigen::Vector3d EulerUnwrapper::next(const Eigen::Matrix3d& R, const Eigen::Vector3d& omega,
                                     double h) {
  const Eigen::Vector3d principal = eulerFromRotation(R);
  if (!have_) {
    eta_ = principal;
    jump_ = 0.0;
  } else {
    Eigen::Vector3d predicted = eta_;
    if (std::abs(std::cos(eta_[1])) >= cosFloor_) {
      predicted.noalias() += h * (eulerRateMatrix(eta_) * omega_);
    }
    eta_ = eulerNearest(principal, predicted);
    jump_ = (eta_ - predicted).cwiseAbs().maxCoeff();
  }
  omega_ = omega;
  have_ = true;
  return eta_;
}

// ---- the model ----------------------------------------------------------------------------

EulerQuadrotor::EulerQuadrotor(double gravity, const Eigen::Vector3d& drag)
    : gravity_(gravity), drag_(drag) {
  if (!(std::isfinite(gravity) && gravity > 0.0)) {
    throw ConfigError("EulerQuadrotor: gravity must be positive and finite");
  }
  if (!(drag.allFinite() && (drag.array() >= 0.0).all())) {
    throw ConfigError("EulerQuadrotor: drag must be finite and >= 0");
  }
  hasDrag_ = (drag_.array() != 0.0).any();
}

EulerQuadrotor::Flow EulerQuadrotor::flow(const Point& x, const Input& u) const {
  const Eigen::Vector3d& eta = x.get<"eta">();
  const double sf = std::sin(eta[0]), cf = std::cos(eta[0]);
  const double st = std::sin(eta[1]), ct = std::cos(eta[1]);
  const double sp = std::sin(eta[2]), cp = std::cos(eta[2]);
  const double a = sf * u[2] + cf * u[3];
  Flow f;
  f.segment<3>(0) = x.get<"v">();
  f[3] = u[0] * (cp * st * cf + sp * sf);
  f[4] = u[0] * (sp * st * cf - cp * sf);
  f[5] = u[0] * (ct * cf) - gravity_;
  f[6] = u[1] + (st / ct) * a;
  f[7] = cf * u[2] - sf * u[3];
  f[8] = a / ct;
  if (hasDrag_) {
    f.segment<3>(3) += drag::acceleration<double>(eulerToRotation(eta), drag_, x.get<"v">());
  }
  return f;
}

void EulerQuadrotor::flowAndJacobians(const Point& x, const Input& u, Flow& f, JacobianX& Jx,
                                      JacobianU& Ju) const {
  const Eigen::Vector3d& eta = x.get<"eta">();
  const double sf = std::sin(eta[0]), cf = std::cos(eta[0]);
  const double st = std::sin(eta[1]), ct = std::cos(eta[1]);
  const double sp = std::sin(eta[2]), cp = std::cos(eta[2]);
  const double ic = 1.0 / ct, tt = st * ic;
  const double aT = u[0];
  const double a = sf * u[2] + cf * u[3];  // ∂a/∂φ = b
  const double b = cf * u[2] - sf * u[3];  // ∂b/∂φ = −a
  const Eigen::Vector3d z(cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf);  // R(η) e₃

  f.segment<3>(0) = x.get<"v">();
  f.segment<3>(3) = aT * z;
  f[5] -= gravity_;
  f[6] = u[1] + tt * a;
  f[7] = b;
  f[8] = a * ic;

  Jx.setZero();
  Jx.block<3, 3>(0, 3).setIdentity();
  // a_T ∂z/∂φ, ∂z/∂θ, ∂z/∂ψ
  Jx(3, 6) = aT * (-cp * st * sf + sp * cf);
  Jx(4, 6) = aT * (-sp * st * sf - cp * cf);
  Jx(5, 6) = -aT * ct * sf;
  Jx(3, 7) = aT * cp * ct * cf;
  Jx(4, 7) = aT * sp * ct * cf;
  Jx(5, 7) = -aT * st * cf;
  Jx(3, 8) = -aT * z[1];
  Jx(4, 8) = aT * z[0];
  // ∂(W⁻¹ω)/∂η
  Jx(6, 6) = tt * b;
  Jx(6, 7) = a * ic * ic;
  Jx(7, 6) = -a;
  Jx(8, 6) = b * ic;
  Jx(8, 7) = a * st * ic * ic;

  Ju.setZero();
  Ju.block<3, 1>(3, 0) = z;
  Ju(6, 1) = 1.0;
  Ju(6, 2) = sf * tt;
  Ju(6, 3) = cf * tt;
  Ju(7, 2) = cf;
  Ju(7, 3) = -sf;
  Ju(8, 2) = sf * ic;
  Ju(8, 3) = cf * ic;
  if (hasDrag_) {
    const Eigen::Matrix3d R = eulerToRotation(eta);
    f.segment<3>(3) += drag::acceleration<double>(R, drag_, x.get<"v">());
    Jx.block<3, 3>(3, 3) += drag::velocityJacobian(R, drag_);
    Jx.block<3, 3>(3, 6) += drag::eulerJacobian(R, drag_, x.get<"v">(), eta[0]);
  }
}

void EulerQuadrotor::flowJacobians(const Point& x, const Input& u, JacobianX& Jx,
                                   JacobianU& Ju) const {
  Flow f;
  flowAndJacobians(x, u, f, Jx, Ju);
}

EulerQuadrotor::Point EulerQuadrotor::fromQuadrotor(const models::Quadrotor::Point& x,
                                                    const Eigen::Vector3d& etaNear) {
  const Eigen::Vector3d eta = eulerNearest(eulerFromRotation(x.get<"R">().matrix()), etaNear);
  return Point(x.get<"p">(), x.get<"v">(), eta);
}

models::Quadrotor::Point EulerQuadrotor::toQuadrotor(const Point& x) {
  return models::Quadrotor::Point(x.get<"p">(), x.get<"v">(),
                                  Rotation::fromMatrix(eulerToRotation(x.get<"eta">())));
}

// ---- parameters ---------------------------------------------------------------------------

void EulerMpcParams::validate() const {
  const auto require = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("EulerMpcParams: " + what);
  };
  require(horizon >= 1, "horizon must be >= 1, got " + std::to_string(horizon));
  require(std::isfinite(dt) && dt > 0.0, "dt must be positive and finite");
  require(q.allFinite() && (q.array() > 0.0).all(), "q (state weight) must be positive");
  require(r.allFinite() && (r.array() > 0.0).all(), "r (input weight) must be positive");
  require(p.allFinite() && (p.array() > 0.0).all(), "p (terminal weight) must be positive");
  require(std::isfinite(gravity) && gravity > 0.0, "gravity must be positive and finite");
  require(std::isfinite(thrustMin) && thrustMin >= 0.0, "thrustMin must be >= 0");
  require(std::isfinite(thrustMax) && thrustMax > thrustMin, "thrustMax must exceed thrustMin");
  require(thrustMax > gravity, "thrustMax must exceed gravity (the vehicle must hover)");
  require(std::isfinite(rateMax) && rateMax > 0.0, "rateMax must be positive and finite");
  require(std::isfinite(singularityCos) && singularityCos > 0.0 && singularityCos < 1.0,
          "singularityCos must lie in (0, 1)");
  require(std::isfinite(branchJumpTolerance) && branchJumpTolerance > 0.0,
          "branchJumpTolerance must be positive");
}

// ---- the controller -----------------------------------------------------------------------

struct EulerMpc::Impl {
  using Mpc = OnManifoldMpc<EulerQuadrotor>;
  using EPoint = EulerQuadrotor::Point;

  static Mpc::Settings settings(const Params& p) {
    Mpc::Settings s;
    s.horizon = p.horizon;
    s.dt = p.dt;
    s.Q = p.q.asDiagonal();
    s.R = p.r.asDiagonal();
    s.P = p.p.asDiagonal();
    s.uMin = Input(p.thrustMin, -p.rateMax, -p.rateMax, -p.rateMax);
    s.uMax = Input(p.thrustMax, p.rateMax, p.rateMax, p.rateMax);
    s.defect = p.defect ? DefectHandling::Exact : DefectHandling::Off;
    return s;
  }

  explicit Impl(const Params& p)
      : mpc(EulerQuadrotor(p.gravity, p.drag), settings(p)),
        uMin(mpc.settings().uMin),
        uMax(mpc.settings().uMax),
        anchor(p.singularityCos) {
    xd.assign(p.horizon + 1,
              EPoint(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
    ud.assign(p.horizon + 1, Input::Zero());
  }

  Input clip(const Input& u) const { return u.cwiseMax(uMin).cwiseMin(uMax); }

  Mpc mpc;
  Input uMin, uMax;
  EulerUnwrapper anchor;  // continuous in time: sample 0 of each step
  double tPrev = 0.0;
  std::vector<EPoint> xd;
  std::vector<Input> ud;
  Eigen::Vector3d etaMeasured = Eigen::Vector3d::Zero();
};

EulerMpc::EulerMpc(const Params& params) : params_(params) {
  params_.validate();
  impl_ = std::make_unique<Impl>(params_);
}

EulerMpc::~EulerMpc() = default;

const EulerQuadrotor& EulerMpc::model() const {
  return impl_->mpc.system();
}

const Eigen::Vector3d& EulerMpc::referenceEuler(int k) const {
  if (k < 0 || k > params_.horizon) {
    throw ConfigError("EulerMpc::referenceEuler: sample index " + std::to_string(k) +
                      " outside 0..N = " + std::to_string(params_.horizon));
  }
  return impl_->xd[static_cast<std::size_t>(k)].get<"eta">();
}

const Eigen::Vector3d& EulerMpc::measuredEuler() const {
  return impl_->etaMeasured;
}

void EulerMpc::reset() {
  impl_->mpc.reset();
  impl_->anchor.reset();
}

void EulerMpc::predictedPositions(std::vector<Eigen::Vector3d>& out) const {
  out.clear();
  for (const auto& x : impl_->mpc.lastResult().predicted) out.push_back(x.get<"p">());
}

ControlOutput EulerMpc::step(double t, const models::Quadrotor::Point& x,
                             const reference::QuadrotorReference& ref) {
  if (!std::isfinite(t)) throw NonFiniteError("EulerMpc::step: time is not finite");
  ommpc::detail::requireFinite(x.get<"p">(), "EulerMpc::step: estimated position");
  ommpc::detail::requireFinite(x.get<"v">(), "EulerMpc::step: estimated velocity");
  ommpc::detail::requireFinite(x.get<"R">().quaternion().coeffs(),
                               "EulerMpc::step: estimated attitude");

  Impl& m = *impl_;
  const int N = params_.horizon;
  const double dt = params_.dt;
  const double cosMin = params_.singularityCos;

  // Reference window in Euler angles: sample 0 continues the previous step's sample 0 (the
  // anchor), samples 1..N continue from sample 0 (a copy of the anchor).
  const double gap = t - m.tPrev;
  if (!(m.anchor.hasPrevious() && gap >= 0.0 && gap < 10.0 * dt)) m.anchor.reset();
  EulerUnwrapper window = m.anchor;
  int singularK = -1, jumpK = -1;
  double singularCos = 1.0, singularPitch = 0.0, jump = 0.0;
  for (int k = 0; k <= N; ++k) {
    models::Quadrotor::Point xq;
    Input u;
    ref.sample(t + k * dt, xq, u);
    const Eigen::Matrix3d R = xq.get<"R">().matrix();
    const Eigen::Vector3d omega = u.tail<3>();
    if (k == 0) {
      m.anchor.next(R, omega, gap);
      window = m.anchor;
    } else {
      window.next(R, omega, dt);
    }
    if (window.lastJump() > params_.branchJumpTolerance && jumpK < 0) {
      jumpK = k;
      jump = window.lastJump();
    }
    const double c = eulerCosPitch(R);
    if (c < cosMin && singularK < 0) {
      singularK = k;
      singularCos = c;
      singularPitch = pitchDeg(R);
    }
    Impl::EPoint& xk = m.xd[static_cast<std::size_t>(k)];
    xk.get<"p">() = xq.get<"p">();
    xk.get<"v">() = xq.get<"v">();
    xk.get<"eta">() = window.last();
    m.ud[static_cast<std::size_t>(k)] = u;
  }
  m.tPrev = t;

  // The estimate in the representation nearest η^d_0.
  const Eigen::Matrix3d Rm = x.get<"R">().matrix();
  const double cm = eulerCosPitch(Rm);
  m.etaMeasured = eulerNearest(eulerFromRotation(Rm), m.xd[0].get<"eta">());

  ControlOutput out;
  const Input safe = m.clip(m.ud[0]);
  char buf[256];
  if (cm < cosMin || singularK >= 0) {
    if (cm < cosMin) {
      std::snprintf(buf, sizeof buf,
                    "Euler-angle singularity: pitch %.1f° at t = %.3f s (measured attitude, "
                    "|cos θ| = %.3g < %.3g)",
                    pitchDeg(Rm), t, cm, cosMin);
    } else {
      std::snprintf(buf, sizeof buf,
                    "Euler-angle singularity: pitch %.1f° at t = %.3f s (reference sample %d of "
                    "the horizon, |cos θ| = %.3g < %.3g)",
                    singularPitch, t + singularK * dt, singularK, singularCos, cosMin);
    }
    out.ok = false;
    out.failure = buf;
    out.u = safe;
    m.mpc.reset();
    return out;
  }
  if (jumpK >= 0) {
    std::snprintf(buf, sizeof buf,
                  "Euler-angle branch jump: the reference angles jump by %.2f rad at t = %.3f s "
                  "(reference sample %d of the horizon, tolerance %.2f rad)",
                  jump, t + jumpK * dt, jumpK, params_.branchJumpTolerance);
    out.ok = false;
    out.failure = buf;
    out.u = safe;
    m.mpc.reset();
    return out;
  }

  const Impl::EPoint xe(x.get<"p">(), x.get<"v">(), m.etaMeasured);
  const Impl::Mpc::Result& res =
      m.mpc.step(xe, std::span<const Impl::EPoint>(m.xd), std::span<const Input>(m.ud));
  out.iterations = res.iterations;
  if (res.fallback) {
    std::snprintf(buf, sizeof buf, "Euler-angle MPC: QP not solved at t = %.3f s (%s: %s)", t,
                  qp::toString(res.status), res.message ? res.message : "");
    out.ok = false;
    out.failure = buf;
    out.u = res.u.allFinite() ? res.u : safe;
    return out;
  }
  if (!res.u.allFinite()) {
    std::snprintf(buf, sizeof buf, "Euler-angle MPC: non-finite command at t = %.3f s", t);
    out.ok = false;
    out.failure = buf;
    out.u = safe;
    m.mpc.reset();
    return out;
  }
  out.u = res.u;
  return out;
}

QuadrotorControllerPtr makeEulerMpc(const EulerMpcParams& params) {
  return std::make_unique<EulerMpc>(params);
}

}  // namespace ommpc::control
