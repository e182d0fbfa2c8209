#include "ommpc/control/attitude_mpc.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "ommpc/errors.hpp"
#include "ommpc/mpc/controller.hpp"

// The 8x3 solvers are instantiated in attitude_mpc_qp.cpp (compiled in parallel with this file).
namespace ommpc::qp {
extern template class InteriorPointSolver<8, 3>;
extern template class ActiveSetSolver<8, 3>;
extern template class Solver<8, 3>;
}  // namespace ommpc::qp

namespace ommpc::control {

namespace {

constexpr double kPi = std::numbers::pi;

void require(bool ok, const char* owner, const std::string& what) {
  if (!ok) throw ConfigError(std::string(owner) + ": " + what);
}

bool positiveFinite(double v) {
  return std::isfinite(v) && v > 0.0;
}

template <int N>
bool allPositiveFinite(const Eigen::Matrix<double, N, 1>& v) {
  return v.allFinite() && (v.array() > 0.0).all();
}

}  // namespace

// ---- AttitudeCommandModel ---------------------------------------------------------------------

void AttitudeCommandModelParams::validate() const {
  const char* o = "AttitudeCommandModelParams";
  require(positiveFinite(gravity), o, "gravity must be positive and finite");
  require(positiveFinite(tauRoll), o, "tauRoll must be positive and finite");
  require(positiveFinite(tauPitch), o, "tauPitch must be positive and finite");
  require(positiveFinite(gainRoll), o, "gainRoll must be positive and finite");
  require(positiveFinite(gainPitch), o, "gainPitch must be positive and finite");
  require(std::isfinite(yaw), o, "yaw must be finite");
  require(std::isfinite(discretizationDt) && discretizationDt >= 0.0, o,
          "discretizationDt must be >= 0 and finite");
  require(substeps >= 1 && substeps <= 1000, o, "substeps must lie in [1, 1000]");
  require(drag.allFinite() && (drag.array() >= 0.0).all(), o, "drag must be finite and >= 0");
}

AttitudeCommandModel::AttitudeCommandModel(const Params& params) : params_(params) {
  params_.validate();
  cy_ = std::cos(params_.yaw);
  sy_ = std::sin(params_.yaw);
  hasDrag_ = (params_.drag.array() != 0.0).any();
}

Eigen::Vector3d AttitudeCommandModel::thrustAxis(double roll, double pitch) const {
  const double bx = std::sin(pitch) * std::cos(roll), by = -std::sin(roll);
  return Eigen::Vector3d(cy_ * bx - sy_ * by, sy_ * bx + cy_ * by,
                         std::cos(pitch) * std::cos(roll));
}

void AttitudeCommandModel::continuousJacobians(const Point& x, const Input& u, JacobianX& Jx,
                                               JacobianU& Ju) const {
  const double cr = std::cos(x[kRoll]), sr = std::sin(x[kRoll]);
  const double cp = std::cos(x[kPitch]), sp = std::sin(x[kPitch]);
  const double aT = u[kThrust];
  // body-yaw-frame thrust axis b = (sθ cφ, −sφ, cθ cφ) and its partial derivatives
  const double bx = sp * cr, by = -sr, bz = cp * cr;
  const double bxR = -sp * sr, byR = -cr, bzR = -cp * sr;
  const double bxP = cp * cr, bzP = -sp * cr;
  Jx.setZero();
  Jx.block<3, 3>(kPos, kVel).setIdentity();
  Jx(kVel + 0, kRoll) = aT * (cy_ * bxR - sy_ * byR);
  Jx(kVel + 1, kRoll) = aT * (sy_ * bxR + cy_ * byR);
  Jx(kVel + 2, kRoll) = aT * bzR;
  Jx(kVel + 0, kPitch) = aT * cy_ * bxP;
  Jx(kVel + 1, kPitch) = aT * sy_ * bxP;
  Jx(kVel + 2, kPitch) = aT * bzP;
  Jx(kRoll, kRoll) = -1.0 / params_.tauRoll;
  Jx(kPitch, kPitch) = -1.0 / params_.tauPitch;
  Ju.setZero();
  Ju(kVel + 0, kThrust) = cy_ * bx - sy_ * by;
  Ju(kVel + 1, kThrust) = sy_ * bx + cy_ * by;
  Ju(kVel + 2, kThrust) = bz;
  Ju(kRoll, kRollCmd) = params_.gainRoll / params_.tauRoll;
  Ju(kPitch, kPitchCmd) = params_.gainPitch / params_.tauPitch;
  if (hasDrag_) {
    const Eigen::Matrix3d R = drag::zyx<double>(x[kRoll], x[kPitch], params_.yaw);
    const Eigen::Vector3d v = x.segment<3>(kVel);
    Jx.block<3, 3>(kVel, kVel) += drag::velocityJacobian(R, params_.drag);
    Jx.block<3, 2>(kVel, kRoll) += drag::eulerJacobian(R, params_.drag, v, x[kRoll]).leftCols<2>();
  }
}

void AttitudeCommandModel::flowJacobians(const Point& x, const Input& u, JacobianX& Jx,
                                         JacobianU& Ju) const {
  Flow f;
  flowAndJacobians(x, u, f, Jx, Ju);
}

void AttitudeCommandModel::flowAndJacobians(const Point& x, const Input& u, Flow& f, JacobianX& Jx,
                                            JacobianU& Ju) const {
  const double H = params_.discretizationDt;
  if (!(H > 0.0)) {
    f = field<double>(x, u);
    continuousJacobians(x, u, Jx, Ju);
    return;
  }
  // RK4 stages with their derivatives with respect to the initial state (D) and the input (E):
  // stage point x_i = x_s + c_i h k_{i−1}, k_i = f(x_i, u), dk_i = J_x(x_i) dx_i (+ J_u(x_i)).
  const double h = H / params_.substeps;
  const JacobianX I = JacobianX::Identity();
  Point xs = x;
  JacobianX D = I;
  JacobianU E = JacobianU::Zero();
  JacobianX Ax;
  JacobianU Bu;
  JacobianX Kx[4];
  JacobianU Ku[4];
  Point k[4];
  static constexpr double c[4] = {0.0, 0.5, 0.5, 1.0};
  for (int s = 0; s < params_.substeps; ++s) {
    for (int i = 0; i < 4; ++i) {
      Point xi = xs;
      JacobianX Di = D;
      JacobianU Ei = E;
      if (i > 0) {
        xi.noalias() += (c[i] * h) * k[i - 1];
        Di.noalias() += (c[i] * h) * Kx[i - 1];
        Ei.noalias() += (c[i] * h) * Ku[i - 1];
      }
      k[i] = field<double>(xi, u);
      continuousJacobians(xi, u, Ax, Bu);
      Kx[i] = Ax.lazyProduct(Di);
      Ku[i] = Ax.lazyProduct(Ei) + Bu;
    }
    xs += (h / 6.0) * (k[0] + 2.0 * k[1] + 2.0 * k[2] + k[3]);
    D += (h / 6.0) * (Kx[0] + 2.0 * Kx[1] + 2.0 * Kx[2] + Kx[3]);
    E += (h / 6.0) * (Ku[0] + 2.0 * Ku[1] + 2.0 * Ku[2] + Ku[3]);
  }
  f = (xs - x) / H;
  Jx = (D - I) / H;
  Ju = E / H;
}

// ---- AttitudeMpcParams -------------------------------------------------------------------------

void AttitudeMpcParams::validate() const {
  const char* o = "AttitudeMpc::Params";
  require(positiveFinite(tauRoll), o, "tauRoll must be positive and finite");
  require(positiveFinite(tauPitch), o, "tauPitch must be positive and finite");
  require(positiveFinite(gainRoll), o, "gainRoll must be positive and finite");
  require(positiveFinite(gainPitch), o, "gainPitch must be positive and finite");
  require(positiveFinite(gravity), o, "gravity must be positive and finite");
  require(horizon >= 1 && horizon <= 400, o,
          "horizon must lie in [1, 400], got " + std::to_string(horizon));
  require(positiveFinite(dt), o, "dt must be positive and finite");
  require(mpcEvery >= 1, o, "mpcEvery must be >= 1, got " + std::to_string(mpcEvery));
  require(substeps >= 1 && substeps <= 1000, o, "substeps must lie in [1, 1000]");
  require(allPositiveFinite(stateWeight), o, "stateWeight entries must be positive and finite");
  require(allPositiveFinite(inputWeight), o, "inputWeight entries must be positive and finite");
  require(terminalFromRiccati || allPositiveFinite(terminalWeight), o,
          "terminalWeight entries must be positive and finite");
  require(std::isfinite(maxTilt) && maxTilt > 0.0 && maxTilt < 0.5 * kPi, o,
          "maxTilt must lie in (0, pi/2) rad");
  require(std::isfinite(thrustMin) && thrustMin >= 0.0, o, "thrustMin must be >= 0 and finite");
  require(std::isfinite(thrustMax) && thrustMax > gravity, o,
          "thrustMax must be finite and exceed gravity (the vehicle must be able to hover)");
  require(thrustMin < gravity, o, "thrustMin must be below gravity");
  require(solver.maxIterations >= 1, o, "solver.maxIterations must be >= 1");
  require(positiveFinite(solver.tolerance), o, "solver.tolerance must be positive");
  require(positiveFinite(innerPeriod), o, "innerPeriod must be positive and finite");
  require(std::isfinite(yawGain) && yawGain >= 0.0, o, "yawGain must be >= 0 and finite");
  require(positiveFinite(rateMax), o, "rateMax must be positive and finite");
}

AttitudeCommandModelParams AttitudeMpcParams::model() const {
  AttitudeCommandModelParams m;
  m.gravity = gravity;
  m.tauRoll = tauRoll;
  m.tauPitch = tauPitch;
  m.gainRoll = gainRoll;
  m.gainPitch = gainPitch;
  m.yaw = 0.0;
  m.discretizationDt = dt;
  m.substeps = substeps;
  m.drag = drag;
  return m;
}

// ---- AttitudeMpc -------------------------------------------------------------------------------

namespace {

using Model = AttitudeCommandModel;
using Mpc = OnManifoldMpc<Model>;
using Mat8 = Eigen::Matrix<double, 8, 8>;
using Mat83 = Eigen::Matrix<double, 8, 3>;

/// The discrete LQR cost-to-go of the model linearized at hover (yaw 0), by iterating the
/// Riccati recursion to its fixed point (construction time only).
Mat8 hoverRiccati(const Model& model, const Mat8& Q, const Eigen::Matrix3d& R, double dt) {
  Model::JacobianX Jx;
  Model::JacobianU Ju;
  const Model::Input u(0.0, 0.0, model.params().gravity);
  model.flowJacobians(Model::Point::Zero(), u, Jx, Ju);
  const Mat8 A = Mat8::Identity() + dt * Jx;
  const Mat83 B = dt * Ju;
  Mat8 P = Q;
  for (int it = 0; it < 20000; ++it) {
    const Eigen::Matrix3d S = R + B.transpose() * P.lazyProduct(B);
    const Eigen::Matrix<double, 3, 8> K = S.ldlt().solve(B.transpose() * P.lazyProduct(A));
    const Mat8 Acl = A - B * K;
    Mat8 Pn = Q + A.transpose().lazyProduct(P.lazyProduct(Acl));
    Pn = (0.5 * (Pn + Pn.transpose())).eval();
    const double change = (Pn - P).cwiseAbs().maxCoeff();
    P = Pn;
    if (change <= 1e-11 * (1.0 + P.cwiseAbs().maxCoeff())) break;
  }
  if (!P.allFinite()) throw ConfigError("AttitudeMpc: the hover Riccati iteration diverged");
  return P;
}

Mpc::Settings mpcSettings(const AttitudeMpcParams& p, const Model& model) {
  Mpc::Settings s;
  s.horizon = p.horizon;
  s.dt = p.dt;
  s.Q = p.stateWeight.asDiagonal();
  s.R = p.inputWeight.asDiagonal();
  s.P = p.terminalFromRiccati ? hoverRiccati(model, s.Q, s.R, p.dt)
                              : Mat8(p.terminalWeight.asDiagonal());
  s.uMin = Model::Input(-p.maxTilt, -p.maxTilt, p.thrustMin);
  s.uMax = Model::Input(p.maxTilt, p.maxTilt, p.thrustMax);
  s.defect = DefectHandling::Exact;
  s.jacobians = JacobianMethod::Best;
  s.solver = p.solver;
  s.warmStart = true;
  return s;
}

/// R_z(ψ)ᵀ a for cos ψ = c, sin ψ = s.
Eigen::Vector3d unturn(double c, double s, const Eigen::Vector3d& a) {
  return Eigen::Vector3d(c * a.x() + s * a.y(), -s * a.x() + c * a.y(), a.z());
}

double clampAbs(double v, double m) {
  return std::clamp(v, -m, m);
}

}  // namespace

struct AttitudeMpc::Impl {
  enum class Failure { None, Tilt, Inverted, Qp };

  explicit Impl(const Params& params)
      : p(params),
        model((params.validate(), params.model())),
        mpc(model, mpcSettings(params, model)),
        xd(static_cast<std::size_t>(params.horizon) + 1, Model::Point::Zero()),
        ud(static_cast<std::size_t>(params.horizon) + 1, Model::Input::Zero()),
        xr(models::Quadrotor().manifold().identity()) {
    clear();
  }

  void clear() {
    calls = 0;
    solves = 0;
    cmd = Eigen::Vector3d(0.0, 0.0, p.gravity);
    failure = Failure::None;
    mpc.reset();
  }

  /// Reference stage k in the heading frame (cos ψ₀ = c, sin ψ₀ = s); returns the roll and
  /// pitch the reference needs before clamping, and whether its thrust axis points down.
  void referenceStage(double c, double s, const models::Quadrotor::Point& x,
                      const models::Quadrotor::Input& u, Model::Point& out, Model::Input& uout,
                      double& rollNeed, double& pitchNeed, bool& inverted) const {
    out.segment<3>(Model::kPos) = unturn(c, s, x.get<"p">());
    out.segment<3>(Model::kVel) = unturn(c, s, x.get<"v">());
    const Eigen::Matrix3d Rd = x.get<"R">().matrix();
    const Eigen::Vector3d z = unturn(c, s, Rd.col(2));
    // ż = R^d (ω × e₃) = R^d (ω_y, −ω_x, 0)
    const Eigen::Vector3d zdot = unturn(c, s, Rd.col(0) * u[2] - Rd.col(1) * u[1]);
    const double rho2 = z.x() * z.x() + z.z() * z.z();
    const double rho = std::sqrt(rho2);
    double roll = std::atan2(-z.y(), rho);
    double pitch = std::atan2(z.x(), z.z());
    rollNeed = roll;
    pitchNeed = pitch;
    inverted = !(z.z() > 0.0);
    double rollRate = 0.0, pitchRate = 0.0;
    if (p.attitudeRateFeedForward && rho > 1e-6) {
      rollRate = -zdot.y() / rho;
      pitchRate = (z.z() * zdot.x() - z.x() * zdot.z()) / rho2;
    }
    if (std::abs(roll) > p.maxTilt) {
      roll = clampAbs(roll, p.maxTilt);
      rollRate = 0.0;
    }
    if (std::abs(pitch) > p.maxTilt) {
      pitch = clampAbs(pitch, p.maxTilt);
      pitchRate = 0.0;
    }
    out[Model::kRoll] = roll;
    out[Model::kPitch] = pitch;
    uout[Model::kRollCmd] = (roll + p.tauRoll * rollRate) / p.gainRoll;
    uout[Model::kPitchCmd] = (pitch + p.tauPitch * pitchRate) / p.gainPitch;
    uout[Model::kThrust] = u[0];
  }

  void solve(double t, const models::Quadrotor::Point& x, const Eigen::Vector3d& euler,
             const reference::QuadrotorReference& ref) {
    const double c = std::cos(euler.z()), s = std::sin(euler.z());
    Model::Point x0;
    x0.segment<3>(Model::kPos) = unturn(c, s, x.get<"p">());
    x0.segment<3>(Model::kVel) = unturn(c, s, x.get<"v">());
    x0[Model::kRoll] = euler.x();
    x0[Model::kPitch] = euler.y();
    failure = Failure::None;
    for (int k = 0; k <= p.horizon; ++k) {
      ref.sample(t + k * p.dt, xr, ur);
      double rollNeed = 0.0, pitchNeed = 0.0;
      bool inverted = false;
      const auto kk = static_cast<std::size_t>(k);
      referenceStage(c, s, xr, ur, xd[kk], ud[kk], rollNeed, pitchNeed, inverted);
      if (k == 0) {
        needRoll = rollNeed;
        needPitch = pitchNeed;
        if (inverted) {
          failure = Failure::Inverted;
        } else if (std::abs(rollNeed) > p.maxTilt + 1e-9 ||
                   std::abs(pitchNeed) > p.maxTilt + 1e-9) {
          failure = Failure::Tilt;
        }
      }
    }
    const Mpc::Result& r = mpc.step(x0, std::span<const Model::Point>(xd.data(), xd.size()),
                                    std::span<const Model::Input>(ud.data(), ud.size()));
    cmd = r.u;
    iterations = r.iterations;
    ++solves;
    failTime = t;
    if (r.fallback && failure == Failure::None) {
      failure = Failure::Qp;
      qpMessage = r.message;
    }
  }

  std::string message() const {
    char buf[256];
    constexpr double deg = 180.0 / kPi;
    switch (failure) {
      case Failure::Inverted:
        std::snprintf(buf, sizeof buf,
                      "attitude-mpc: at t = %.3f s the reference thrust axis points below the "
                      "horizon (inverted flight), which the roll/pitch model (|phi|, |theta| <= "
                      "%.1f deg) cannot represent; flying saturated",
                      failTime, p.maxTilt * deg);
        break;
      case Failure::Tilt:
        std::snprintf(buf, sizeof buf,
                      "attitude-mpc: at t = %.3f s the reference needs roll %.1f deg, pitch %.1f "
                      "deg, beyond the model's +-%.1f deg roll/pitch command limit; flying "
                      "saturated",
                      failTime, needRoll * deg, needPitch * deg, p.maxTilt * deg);
        break;
      case Failure::Qp:
        std::snprintf(buf, sizeof buf,
                      "attitude-mpc: at t = %.3f s the QP was not solved (%s); safe command",
                      failTime, qpMessage);
        break;
      case Failure::None:
        return {};
    }
    return std::string(buf);
  }

  Params p;
  Model model;
  Mpc mpc;
  std::vector<Model::Point> xd;
  std::vector<Model::Input> ud;
  models::Quadrotor::State quadState;
  models::Quadrotor::Point xr;
  models::Quadrotor::Input ur = models::Quadrotor::Input::Zero();
  Eigen::Vector3d cmd = Eigen::Vector3d::Zero();
  long calls = 0;
  long solves = 0;
  int iterations = 0;
  Failure failure = Failure::None;
  double needRoll = 0.0, needPitch = 0.0, failTime = 0.0;
  const char* qpMessage = "";
};

AttitudeMpc::AttitudeMpc(const Params& params) : impl_(std::make_unique<Impl>(params)) {}
AttitudeMpc::~AttitudeMpc() = default;

double AttitudeMpc::period() const {
  return impl_->p.innerPeriod;
}
const AttitudeMpc::Params& AttitudeMpc::params() const {
  return impl_->p;
}
Eigen::Vector3d AttitudeMpc::attitudeCommand() const {
  return impl_->cmd;
}
long AttitudeMpc::solves() const {
  return impl_->solves;
}
void AttitudeMpc::reset() {
  impl_->clear();
}

Eigen::Vector3d AttitudeMpc::eulerZyx(const Eigen::Matrix3d& R) {
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double pitch = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Eigen::Vector3d(roll, pitch, yaw);
}

AttitudeMpc::Input AttitudeMpc::innerLoop(const Params& p, const Eigen::Matrix3d& R,
                                          const Eigen::Vector3d& command, double yawRef,
                                          double yawRateRef) {
  const Eigen::Vector3d e = eulerZyx(R);
  const double rollDot = (p.gainRoll * command[0] - e.x()) / p.tauRoll;
  const double pitchDot = (p.gainPitch * command[1] - e.y()) / p.tauPitch;
  const double yawDot = yawRateRef + p.yawGain * std::remainder(yawRef - e.z(), 2.0 * kPi);
  const double cr = std::cos(e.x()), sr = std::sin(e.x());
  const double cp = std::cos(e.y()), sp = std::sin(e.y());
  Input u;
  u[0] = std::clamp(command[2], p.thrustMin, p.thrustMax);
  // body rates of the ZYX Euler-angle rates
  u[1] = rollDot - sp * yawDot;
  u[2] = cr * pitchDot + sr * cp * yawDot;
  u[3] = -sr * pitchDot + cr * cp * yawDot;
  for (int i = 1; i < 4; ++i) u[i] = std::clamp(u[i], -p.rateMax, p.rateMax);
  if (!u.allFinite()) u = Input(std::clamp(p.gravity, p.thrustMin, p.thrustMax), 0.0, 0.0, 0.0);
  return u;
}

ControlOutput AttitudeMpc::step(double t, const Point& x,
                                const reference::QuadrotorReference& ref) {
  Impl& m = *impl_;
  if (!std::isfinite(t)) throw NonFiniteError("attitude-mpc: the time t is not finite");
  m.quadState.validate(x);
  const Eigen::Matrix3d R = x.get<"R">().matrix();
  ControlOutput out;
  if (m.calls % m.p.mpcEvery == 0) {
    m.solve(t, x, eulerZyx(R), ref);
    out.iterations = m.iterations;
  }
  ++m.calls;
  const reference::FlatOutput flat = ref.trajectory().evaluate(t);
  out.u = innerLoop(m.p, R, m.cmd, flat.heading, flat.headingRate);
  if (m.failure != Impl::Failure::None) {
    out.ok = false;
    out.failure = m.message();
  }
  return out;
}

QuadrotorControllerPtr makeAttitudeMpc(const AttitudeMpcParams& params) {
  return std::make_unique<AttitudeMpc>(params);
}

}  // namespace ommpc::control
