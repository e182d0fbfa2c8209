#include "ommpc/sim/slung_load.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <ostream>

#include "../util/text.hpp"
#include "ommpc/models/instances.hpp"
#include "ommpc/reference/library.hpp"

namespace ommpc::sim {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
using C = SlungLoadConfig;
using J = LoadPath::J;
using models::SlungLoad;

/// The C⁶ smooth step x⁷(1716 − 9009x + 20020x² − 24024x³ + 16380x⁴ − 6006x⁵ + 924x⁶):
/// 0 for x ≤ 0, 1 for x ≥ 1, derivatives 1..6 zero at both ends.
J smoothStep6(const J& x) {
  if (!(x.value() > 0.0)) return J(0.0);
  if (x.value() >= 1.0) return J(1.0);
  const J x2 = x * x, x7 = x2 * x2 * x2 * x;
  return x7 * (1716.0 +
               x * (-9009.0 +
                    x * (20020.0 + x * (-24024.0 + x * (16380.0 + x * (-6006.0 + 924.0 * x))))));
}

/// d/dt of a jet: coefficients (k + 1) c_{k+1}; the top one is unknown and left 0 (the result
/// is exact to one order less).
J derivative(const J& a) {
  J r;
  for (int k = 0; k < J::kOrder; ++k) r.coeff(k) = (k + 1) * a.coeff(k + 1);
  return r;
}

Eigen::Vector3d values(const J (&v)[3], int order) {
  return {v[0].derivative(order), v[1].derivative(order), v[2].derivative(order)};
}

/// The quadrotor's effective flat output (a − g = F / m_Q) for QuadrotorReference.
class QuadOfLoad final : public reference::Trajectory {
 public:
  QuadOfLoad(std::shared_ptr<const LoadPath> path, const SlungLoad& model)
      : path_(std::move(path)), model_(model) {}
  std::string name() const override { return path_->name(); }
  double duration() const override { return path_->duration(); }
  reference::FlatOutput evaluate(double t) const override {
    return loadKinematics(*path_, model_, t).quad;
  }

 private:
  std::shared_ptr<const LoadPath> path_;
  SlungLoad model_;
};

/// The load's path raised by the cable length: what the load-unaware controller flies.
class RaisedLoad final : public reference::Trajectory {
 public:
  RaisedLoad(std::shared_ptr<const LoadPath> path, double L) : path_(std::move(path)), L_(L) {}
  std::string name() const override { return path_->name(); }
  double duration() const override { return path_->duration(); }
  reference::FlatOutput evaluate(double t) const override {
    J p[3];
    path_->position(t, p);
    p[2] += L_;
    return reference::flatOutputFromJets(p[0], p[1], p[2], J(0.0));
  }

 private:
  std::shared_ptr<const LoadPath> path_;
  double L_;
};

models::QuadrotorParams quadParams(const SlungLoad& m, double thrustScale) {
  models::QuadrotorParams p;
  p.gravity = m.params().gravity;
  p.thrustMin = thrustScale * m.params().thrustMin;
  p.thrustMax = thrustScale * m.params().thrustMax;
  p.rateMax = m.params().rateMax;
  return p;
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}
}  // namespace

// ---------------------------------------------------------------------------------------------

const config::Schema<SlungLoadConfig>& slungLoadSchema() {
  static const config::Schema<SlungLoadConfig> schema{
      {"sim", "plant", &C::plant, {"ideal", "realistic"}, "the plant (truth) flown"},
      {"sim", "trajectory", &C::trajectory, {"figure-eight", "transfer"}, "the load's trajectory"},
      {"sim", "seed", &C::seed, "seed of the plant's noise"},
      {"sim", "period", &C::period, 1e-4, 1.0, "control period, s"},
      {"model", "quad_mass", &C::quadMass, 1e-3, 1e4, "m_Q, kg"},
      {"model", "load_mass", &C::loadMass, 1e-3, 1e4, "m_L, kg"},
      {"model", "cable_length", &C::cableLength, 1e-2, 100.0, "L, m"},
      {"reference", "height", &C::height, -1e4, 1e4, "load altitude, m"},
      {"reference", "hover_time", &C::hoverTime, 0.0, 600.0, "hover before the motion, s"},
      {"reference", "size", &C::size, 0.01, 1e3, "figure eight: half-width a, m"},
      {"reference", "speed", &C::speed, 0.0, 50.0, "figure eight: peak load speed, m/s"},
      {"reference", "loops", &C::loops, 1, 1000, "figure eight: times around"},
      {"reference", "ramp_time", &C::rampTime, 0.1, 600.0, "figure eight: speed ramp in/out, s"},
      {"reference", "distance", &C::distance, 0.0, 1e3, "transfer: length of each leg, m"},
      {"reference", "transfer_time", &C::transferTime, 0.1, 600.0, "transfer: each leg, s"},
      {"reference", "overlap", &C::overlap, 0.0, 1.0, "transfer: fraction the legs overlap"},
      {"reference", "settle_time", &C::settleTime, 1.0, 600.0,
       "hover after the motion, s (residual swing scored from 1 s into it)"},
      {"mpc", "horizon", &C::horizon, 1, 2000, "prediction steps N"},
      {"mpc", "dt", &C::dt, 1e-4, 1.0, "prediction step, s"},
      {"mpc", "q_pos", &C::qPos, 1e-9, 1e9, "weight on the load position error"},
      {"mpc", "q_vel", &C::qVel, 1e-9, 1e9, "weight on the load velocity error"},
      {"mpc", "q_att", &C::qAtt, 1e-9, 1e9, "weight on the attitude error"},
      {"mpc", "q_cable", &C::qCable, 1e-9, 1e9, "weight on the cable direction error"},
      {"mpc", "q_cable_rate", &C::qCableRate, 1e-9, 1e9, "weight on the cable rate error"},
      {"mpc", "r_thrust", &C::rThrust, 1e-9, 1e9, "weight on the thrust deviation"},
      {"mpc", "r_rate", &C::rRate, 1e-9, 1e9, "weight on the body-rate deviation"},
      {"mpc", "terminal_scale", &C::terminalScale, 1e-6, 1e6, "P = terminal_scale * Q"},
      {"mpc", "discretization", &C::discretization, {"euler", "midpoint"}, "discrete model"},
      {"mpc", "latency_compensation", &C::latencyCompensation,
       "predict the estimate over the plant's latency"},
      {"unaware", "horizon", &C::unawareHorizon, 1, 2000, "prediction steps N"},
      {"unaware", "dt", &C::unawareDt, 1e-4, 1.0, "prediction step, s"},
      {"unaware", "q_pos", &C::unawareQPos, 1e-9, 1e9, "weight on the quadrotor position error"},
      {"unaware", "q_vel", &C::unawareQVel, 1e-9, 1e9, "weight on its velocity error"},
      {"unaware", "q_att", &C::unawareQAtt, 1e-9, 1e9, "weight on its attitude error"},
      {"unaware", "r_thrust", &C::unawareRThrust, 1e-9, 1e9, "weight on the thrust deviation"},
      {"unaware", "r_rate", &C::unawareRRate, 1e-9, 1e9, "weight on the body-rate deviation"},
      {"plant", "substeps", &C::substeps, 1, 1000, "RK4 steps per control period"},
      {"plant", "thrust_lag", &C::thrustLag, 0.0, 1.0, "first-order thrust lag, s (realistic)"},
      {"plant", "rate_lag", &C::rateLag, 0.0, 1.0, "first-order body-rate lag, s (realistic)"},
      {"plant", "latency", &C::latency, 0.0, 1.0, "command latency, s (realistic)"},
      {"plant", "quad_drag", &C::quadDrag, 0.0, 1e3,
       "linear drag on the quadrotor, N s/m (realistic)"},
      {"plant", "load_drag", &C::loadDrag, 0.0, 1e3, "linear drag on the load, N s/m (realistic)"},
      {"plant", "sensor_pos", &C::sensorPos, 0.0, 10.0, "std of the position noise, m (realistic)"},
      {"plant", "sensor_vel", &C::sensorVel, 0.0, 10.0,
       "std of the velocity noise, m/s (realistic)"},
      {"plant", "sensor_att_deg", &C::sensorAttDeg, 0.0, 90.0,
       "std of the attitude noise, deg (realistic)"},
      {"plant", "sensor_cable_deg", &C::sensorCableDeg, 0.0, 90.0,
       "std of the cable direction noise, deg (realistic)"},
      {"plant", "sensor_cable_rate", &C::sensorCableRate, 0.0, 100.0,
       "std of the cable rate noise, rad/s (realistic)"},
  };
  return schema;
}

SlungLoadConfig SlungLoadConfig::load(const std::string& path) {
  return config::loadFile<SlungLoadConfig>(path);
}

void SlungLoadConfig::read(const config::Reader& root) {
  slungLoadSchema().read(root, *this);
  root.finish();
  validate();
}

void SlungLoadConfig::write(std::ostream& os) const {
  config::Writer w;
  slungLoadSchema().write(w, *this);
  w.write(os, "ommpc sim slung-load: the resolved configuration of this run");
}

void SlungLoadConfig::validate() const {
  slungLoadSchema().validate(*this, "slung-load config");
  modelParams().validate();
  if (trajectory == "figure-eight" && speed > 0.0) {
    // RampedPhase needs the ramps in and out to fit in the motion: ramp ≤ the loops' time.
    const double loopsTime = 2.0 * std::numbers::pi * loops * std::numbers::sqrt2 * size / speed;
    if (rampTime > loopsTime)
      throw ConfigError(
          "slung-load config: reference.ramp_time = " + ommpc::detail::formatNumber(rampTime) +
          " s exceeds the time of the loops (" + ommpc::detail::formatNumber(loopsTime) +
          " s from reference.loops, size and speed)");
  }
  // Before any table is built: the reference stores the attitude every 0.625 ms.
  const double T = duration();
  if (!(T <= kMaxDuration))
    throw ConfigError("slung-load config: the run would last " + ommpc::detail::formatNumber(T) +
                      " s (reference.hover_time, loops, speed, size, ramp_time, transfer_time, "
                      "settle_time), more than " +
                      ommpc::detail::formatNumber(kMaxDuration) + " s");
}

models::SlungLoadParams SlungLoadConfig::modelParams() const {
  models::SlungLoadParams p;
  p.quadMass = quadMass;
  p.loadMass = loadMass;
  p.cableLength = cableLength;
  return p;
}

double SlungLoadConfig::duration() const {
  return LoadPath(*this).duration();
}

// ---------------------------------------------------------------------------------------------

LoadPath::LoadPath(const SlungLoadConfig& cfg)
    : kind_(cfg.trajectory),
      h_(cfg.height),
      hover_(cfg.hoverTime),
      a_(cfg.size),
      rate_(cfg.speed / (std::numbers::sqrt2 * cfg.size)),
      ramp_(cfg.rampTime),
      D_(cfg.distance),
      T_(cfg.transferTime),
      lag_((1.0 - cfg.overlap) * cfg.transferTime),
      loops_(cfg.loops) {
  if (kind_ == "figure-eight") {
    // RampedPhase: ∫ rate = end − start − ramp must be the loops' phase / peak rate.
    const double moving = rate_ > 0.0 ? 2.0 * std::numbers::pi * loops_ / rate_ + ramp_ : 0.0;
    motionEnd_ = hover_ + moving;
    duration_ = motionEnd_ + cfg.settleTime;
  } else if (kind_ == "transfer") {
    motionEnd_ = hover_ + lag_ + T_;
    duration_ = motionEnd_ + cfg.settleTime;
  } else {
    throw ConfigError("slung-load: unknown trajectory '" + kind_ + "' (figure-eight, transfer)");
  }
}

void LoadPath::position(double t, J (&p)[3]) const {
  const double tc = std::clamp(t, 0.0, duration_);
  const J tj = J::variable(tc);
  if (kind_ == "figure-eight") {
    J phi(0.0);
    if (rate_ > 0.0) {
      const reference::RampedPhase phase{hover_, motionEnd_, ramp_};
      phi = rate_ * phase.integral(tj);
    }
    p[0] = a_ * sin(phi);
    p[1] = (0.5 * a_) * sin(2.0 * phi);
  } else {
    p[0] = D_ * smoothStep6((tj - hover_) / T_);
    p[1] = D_ * smoothStep6((tj - hover_ - lag_) / T_);
  }
  p[2] = J(h_);
}

LoadKinematics loadKinematics(const LoadPath& path, const SlungLoad& model, double t) {
  const double G = model.params().gravity, L = model.params().cableLength;
  const double mr = model.params().loadMass / model.params().quadMass;
  J p[3];
  path.position(t, p);
  J am[3], q[3], xq[3], f[3];  // p̈ − g, the cable direction, the quadrotor, F / m_Q
  for (int i = 0; i < 3; ++i) am[i] = derivative(derivative(p[i]));
  am[2] += G;
  const J n = sqrt(am[0] * am[0] + am[1] * am[1] + am[2] * am[2]);
  for (int i = 0; i < 3; ++i) {
    q[i] = -am[i] / n;
    xq[i] = p[i] - L * q[i];
    f[i] = derivative(derivative(xq[i])) + mr * am[i];
  }
  f[2] += G;
  LoadKinematics k;
  k.p = values(p, 0);
  k.v = values(p, 1);
  k.q = values(q, 0).normalized();
  k.w = k.q.cross(values(q, 1));
  k.quad.p = values(xq, 0);
  k.quad.v = values(xq, 1);
  k.quad.a = values(f, 0) + model.gravityVector();
  k.quad.j = values(f, 1);
  k.quad.s = values(f, 2);
  return k;
}

// ---------------------------------------------------------------------------------------------

SlungLoadReference::SlungLoadReference(const SlungLoad& model, std::shared_ptr<const LoadPath> path)
    : model_(model), path_(std::move(path)) {
  const models::Quadrotor quad(quadParams(model_, 1.0));
  quad_ = std::make_unique<reference::QuadrotorReference>(
      std::make_shared<const QuadOfLoad>(path_, model_), quad);
}

void SlungLoadReference::sample(double t, Point& x, Input& u) const {
  const LoadKinematics k = loadKinematics(*path_, model_, t);
  models::Quadrotor::Point xq;
  quad_->sample(t, xq, u);
  x.get<"p">() = k.p;
  x.get<"v">() = k.v;
  x.get<"R">() = xq.get<"R">();
  x.get<"q">() = UnitVector3::fromUnitUnchecked(k.q);
  x.get<"w">() = k.w;
}

// ---------------------------------------------------------------------------------------------

SlungLoadPlant::SlungLoadPlant(const SlungLoad& model, const SlungLoadConfig& cfg)
    : model_(model),
      realistic_(cfg.plant == "realistic"),
      substeps_(cfg.substeps),
      thrustLag_(cfg.thrustLag),
      rateLag_(cfg.rateLag),
      latency_(cfg.latency),
      dragQ_(realistic_ ? cfg.quadDrag : 0.0),
      dragL_(realistic_ ? cfg.loadDrag : 0.0),
      rng_(cfg.seed),
      x_(model.manifold().identity()) {
  noise_ << Eigen::Vector3d::Constant(cfg.sensorPos), Eigen::Vector3d::Constant(cfg.sensorVel),
      Eigen::Vector3d::Constant(cfg.sensorAttDeg * kDeg),
      Eigen::Vector2d::Constant(cfg.sensorCableDeg * kDeg),
      Eigen::Vector3d::Constant(cfg.sensorCableRate);
}

void SlungLoadPlant::reset(const Point& x, const Input& u) {
  model_.manifold().validate(x);
  x_ = x;
  ua_ = uc_ = u;
  t_ = 0.0;
  delay_ = control::CommandHistory<Input>(latency(), u);
}

void SlungLoadPlant::command(const Input& u) {
  ommpc::detail::requireFinite(u, "SlungLoadPlant::command");
  delay_.push(t_, u);
}

void SlungLoadPlant::advance(double dt) {
  using Vec21 = Eigen::Matrix<double, 21, 1>;  // p, v, R (column-major), q, w
  const double h = dt / substeps_;
  const double mQ = model_.params().quadMass, mL = model_.params().loadMass;
  const double L = model_.params().cableLength, mu = mQ * mL / (mQ + mL);
  const Eigen::Vector3d g = model_.gravityVector();
  // The point masses with external forces F_Q (quadrotor) and F_L (load), the cable taut:
  // T = μ (L |q̇|² + q·r), ω̇ = q × r / L, v̇_L = g + (F_L − T q) / m_L, r = F_L/m_L − (F + F_Q)/m_Q.
  const auto rate = [&](const Vec21& s, const Input& u) {
    const Eigen::Vector3d v = s.segment<3>(3), q = s.segment<3>(15), w = s.segment<3>(18);
    const Eigen::Map<const Eigen::Matrix3d> R(s.data() + 6);
    const Eigen::Vector3d qdot = w.cross(q), vq = v - L * qdot;
    const Eigen::Vector3d F = (mQ * u[0]) * R.col(2), FQ = -dragQ_ * vq, FL = -dragL_ * v;
    const Eigen::Vector3d r = FL / mL - (F + FQ) / mQ;
    const double T = mu * (L * qdot.squaredNorm() + q.dot(r));
    Vec21 d;
    d.segment<3>(0) = v;
    d.segment<3>(3) = g + (FL - T * q) / mL;
    Eigen::Map<Eigen::Matrix3d>(d.data() + 6) = R * so3::hat(u.tail<3>());
    d.segment<3>(15) = qdot;
    d.segment<3>(18) = q.cross(r) / L;
    return d;
  };
  const Eigen::Vector4d tau(thrustLag_, rateLag_, rateLag_, rateLag_);
  for (int s = 0; s < substeps_; ++s) {
    delay_.dropBefore(t_);
    uc_ = delay_.actingAt(t_);
    // The applied input over the substep: the command (ideal) or its first-order lags, exact.
    Input u1 = uc_;
    if (realistic_)
      for (int i = 0; i < 4; ++i)
        if (tau[i] > 0.0) u1[i] = uc_[i] + (ua_[i] - uc_[i]) * std::exp(-h / tau[i]);
    const Input u0 = realistic_ ? ua_ : uc_, um = 0.5 * (u0 + u1);
    Vec21 y;
    y << x_.get<"p">(), x_.get<"v">(), x_.get<"R">().matrix().reshaped(), x_.get<"q">().vector(),
        x_.get<"w">();
    const Vec21 k1 = rate(y, u0), k2 = rate(y + 0.5 * h * k1, um), k3 = rate(y + 0.5 * h * k2, um),
                k4 = rate(y + h * k3, u1);
    y += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    ommpc::detail::requireFinite(y, "SlungLoadPlant::advance: state");
    const Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix3d>(y.data() + 6);
    const Eigen::Vector3d q = y.segment<3>(15).normalized();
    x_.get<"p">() = y.segment<3>(0);
    x_.get<"v">() = y.segment<3>(3);
    x_.get<"R">() = Rotation::fromUnitQuaternionUnchecked(Eigen::Quaterniond(R).normalized());
    x_.get<"q">() = UnitVector3::fromUnitUnchecked(q);
    const Eigen::Vector3d w = y.segment<3>(18);
    x_.get<"w">() = w - w.dot(q) * q;  // the spin about the cable moves nothing
    ua_ = u1;
    t_ += h;
  }
}

SlungLoadPlant::Point SlungLoadPlant::estimate() {
  if (!realistic_) return x_;
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, 14, 1> d;
  for (int i = 0; i < 14; ++i) d[i] = n(rng_) * noise_[i];
  return model_.manifold().boxplus(x_, d);
}

// ---------------------------------------------------------------------------------------------

void SlungLoadMetrics::sample(double /*t*/, const SlungLoad::Point& x, const SlungLoad::Point& xr,
                              const SlungLoad::Input& u, const SlungLoad::Input& /*ur*/,
                              std::span<double> out) const {
  const Eigen::Vector3d& q = x.get<"q">().vector();
  out[0] = (x.get<"p">() - xr.get<"p">()).norm();
  out[1] = (model.quadPosition(x) - model.quadPosition(xr)).norm();
  out[2] = x.get<"R">().quaternion().angularDistance(xr.get<"R">().quaternion()) / kDeg;
  out[3] = angleBetween(q, -Eigen::Vector3d::UnitZ()) / kDeg;
  out[4] = angleBetween(q, xr.get<"q">().vector()) / kDeg;
  out[5] = model.tension(x, u);
}

std::string SlungLoadMetrics::diverged(std::span<const double> row) const {
  for (double v : row)
    if (!std::isfinite(v)) return "a non-finite error";
  if (row[0] > 50.0) return "load position error above 50 m";
  return {};
}

// ---------------------------------------------------------------------------------------------

namespace {
// What both slung-load MPCs set alike: horizon, step, Q = diag(q) (P = terminalScale Q), R =
// diag(rThrust, rRate ×3), the model's input box and the discretization.
template <System Sys, int Dim>
typename OnManifoldMpc<Sys>::Settings diagonalSettings(const Sys& model, int horizon, double dt,
                                                       const Eigen::Matrix<double, Dim, 1>& q,
                                                       double terminalScale, double rThrust,
                                                       double rRate,
                                                       const std::string& discretization) {
  typename OnManifoldMpc<Sys>::Settings s;
  s.horizon = horizon;
  s.dt = dt;
  s.Q = q.asDiagonal();
  s.P = terminalScale * s.Q;
  s.R = Eigen::Vector4d(rThrust, rRate, rRate, rRate).asDiagonal();
  s.uMin = model.inputLowerBound();
  s.uMax = model.inputUpperBound();
  s.discretization = discretization == "euler" ? Discretization::Euler : Discretization::Midpoint;
  return s;
}
}  // namespace

struct UnawareController::Impl {
  double rho;
  models::Quadrotor quad;
  reference::QuadrotorReference ref;
  OnManifoldMpc<models::Quadrotor> mpc;
  static OnManifoldMpc<models::Quadrotor>::Settings settings(const models::Quadrotor& quad,
                                                             const SlungLoadConfig& cfg) {
    Eigen::Matrix<double, 9, 1> qd;
    qd << Eigen::Vector3d::Constant(cfg.unawareQPos), Eigen::Vector3d::Constant(cfg.unawareQVel),
        Eigen::Vector3d::Constant(cfg.unawareQAtt);
    return diagonalSettings(quad, cfg.unawareHorizon, cfg.unawareDt, qd, 1.0, cfg.unawareRThrust,
                            cfg.unawareRRate, cfg.discretization);
  }
  Impl(const SlungLoad& model, std::shared_ptr<const LoadPath> path, const SlungLoadConfig& cfg)
      : rho(model.massRatio()),
        quad(quadParams(model, model.massRatio())),
        ref(std::make_shared<const RaisedLoad>(std::move(path), model.params().cableLength), quad),
        mpc(quad, settings(quad, cfg)) {}
};

UnawareController::UnawareController(const SlungLoad& model, std::shared_ptr<const LoadPath> path,
                                     const SlungLoadConfig& cfg)
    : model_(model), impl_(std::make_unique<Impl>(model, std::move(path), cfg)) {}
UnawareController::~UnawareController() = default;

ControlOutput<SlungLoad> UnawareController::step(const Point& x, double t,
                                                 const Reference<SlungLoad>& /*ref*/) {
  // The quadrotor's own state: what a controller without the load measures and models.
  const models::Quadrotor::Point xq(model_.quadPosition(x), model_.quadVelocity(x), x.get<"R">());
  const auto& r = impl_->mpc.step(xq, t, impl_->ref);
  ControlOutput<SlungLoad> out;
  out.u << r.u[0] / impl_->rho, r.u.tail<3>();  // thrust per total mass -> per quadrotor mass
  out.solved = r.status == qp::Status::Solved;
  out.iterations = r.iterations;
  out.status = static_cast<int>(r.status);
  return out;
}

const std::vector<std::string>& slungLoadControllers() {
  static const std::vector<std::string> names{"ommpc", "ommpc-unaware"};
  return names;
}

OnManifoldMpc<SlungLoad>::Settings slungLoadMpcSettings(const SlungLoadConfig& cfg) {
  const SlungLoad model(cfg.modelParams());
  Eigen::Matrix<double, 14, 1> qd;
  qd << Eigen::Vector3d::Constant(cfg.qPos), Eigen::Vector3d::Constant(cfg.qVel),
      Eigen::Vector3d::Constant(cfg.qAtt), Eigen::Vector2d::Constant(cfg.qCable),
      Eigen::Vector3d::Constant(cfg.qCableRate);
  return diagonalSettings(model, cfg.horizon, cfg.dt, qd, cfg.terminalScale, cfg.rThrust, cfg.rRate,
                          cfg.discretization);
}

// ---------------------------------------------------------------------------------------------

SlungLoadRun runSlungLoadSimulation(const SlungLoadConfig& cfg, const std::string& controller,
                                    const std::function<void(double)>& progress) {
  cfg.validate();
  const SlungLoad model(cfg.modelParams());
  const auto path = std::make_shared<const LoadPath>(cfg);
  const SlungLoadReference ref(model, path);

  std::unique_ptr<Controller<SlungLoad>> ctrl;
  if (controller == "ommpc") {
    ctrl = std::make_unique<MpcController<SlungLoad>>(model, slungLoadMpcSettings(cfg));
  } else if (controller == "ommpc-unaware") {
    ctrl = std::make_unique<UnawareController>(model, path, cfg);
  } else {
    throw ConfigError("slung-load: unknown controller '" + controller + "' (ommpc, ommpc-unaware)");
  }

  SlungLoadPlant plant(model, cfg);
  SlungLoad::Point x0 = model.manifold().identity();
  SlungLoad::Input u0;
  ref.sample(0.0, x0, u0);  // at rest, the load hanging: the reference's start
  plant.reset(x0, u0);

  LoopOptions lo;
  lo.period = cfg.period;
  lo.duration = path->duration();
  lo.latencyCompensation = cfg.latencyCompensation;
  lo.progress = progress;
  SlungLoadRun run;
  run.loop = runClosedLoop(model, plant, *ctrl, ref, SlungLoadMetrics{model}, lo);
  run.loop.robot = "slung-load";
  run.loop.plant = cfg.plant;
  const double calm = path->motionEnd() + 1.0;
  const LoopResult::Stats swing = run.loop.stats("swing_deg", calm);
  run.residualSwingDeg = swing.n ? swing.max : -1.0;  // −1: the run stopped before the hover
  run.loadErrFinalMean = swing.n ? run.loop.stats("load_err", calm).mean : -1.0;
  run.minTension = run.loop.stats("tension").min;
  run.loop.extra = {{"load_mass", cfg.loadMass},
                    {"cable_length", cfg.cableLength},
                    {"motion_end_s", path->motionEnd()},
                    {"residual_swing_deg", run.residualSwingDeg},
                    {"load_err_final_mean", run.loadErrFinalMean},
                    {"tension_min", run.minTension}};
  return run;
}

}  // namespace ommpc::sim
