#include "ommpc/sim/pendulum.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <ostream>

#include "ommpc/models/instances.hpp"

namespace ommpc::sim {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
using P = PendulumConfig;
}  // namespace

const config::Schema<PendulumConfig>& pendulumSchema() {
  static const config::Schema<PendulumConfig> schema{
      {"sim", "plant", &P::plant, {"ideal", "realistic"}, "the plant (truth) the MPC flies"},
      {"sim", "seed", &P::seed, "seed of the plant's noise"},
      {"sim", "duration", &P::duration, 0.01, 3600.0, "run length, s"},
      {"sim", "start_angle_deg", &P::startAngleDeg, 0.0, 180.0,
       "initial error from the reference, deg"},
      {"sim", "period", &P::period, 1e-4, 1.0, "control period, s"},
      {"sim", "settle_time", &P::settleTime, 0.0, 3600.0, "tracking is scored after this time, s"},
      {"model", "gravity_over_length", &P::gravityOverLength, 0.0, 1e4,
       "g / l, 1/s^2 (0: a pointing device)"},
      {"reference", "meridian_rate", &P::meridianRate, 0.0, 50.0,
       "Omega: mean rate along the meridian, rad/s"},
      {"reference", "wobble", &P::wobble, 0.0, 10.0, "a: amplitude of the rate's wobble, rad"},
      {"reference", "wobble_rate", &P::wobbleRate, 0.0, 50.0, "nu: its frequency, rad/s"},
      {"reference", "swing", &P::swing, 0.0, 10.0, "b: amplitude of the meridian's swing, rad"},
      {"reference", "swing_rate", &P::swingRate, 0.0, 50.0, "mu: its frequency, rad/s"},
      {"mpc", "horizon", &P::horizon, 1, 2000, "prediction steps N"},
      {"mpc", "dt", &P::dt, 1e-4, 1.0, "prediction step, s"},
      {"mpc", "q_angle", &P::qAngle, 1e-9, 1e9, "weight on the direction error (rad^2)"},
      {"mpc", "q_rate", &P::qRate, 1e-9, 1e9, "weight on the rate error"},
      {"mpc", "r", &P::r, 1e-9, 1e9, "weight on the input deviation"},
      {"mpc", "terminal_scale", &P::terminalScale, 1e-6, 1e6, "P = terminal_scale * Q"},
      {"mpc", "accel_max", &P::accelMax, 1e-3, 1e6, "bound on each |u_i|, rad/s^2"},
      {"mpc", "discretization", &P::discretization, {"euler", "midpoint"}, "discrete model"},
      {"mpc", "latency_compensation", &P::latencyCompensation,
       "predict the estimate over the plant's latency"},
      {"plant", "substeps", &P::substeps, 1, 1000, "RK4 steps per control period"},
      {"plant", "actuator_lag", &P::actuatorLag, 0.0, 1.0, "first-order input lag, s (realistic)"},
      {"plant", "latency", &P::latency, 0.0, 1.0, "command latency, s (realistic)"},
      {"plant", "disturbance", &P::disturbance, 0.0, 1e3,
       "std of the disturbance acceleration, rad/s^2 (realistic)"},
      {"plant", "sensor_angle_deg", &P::sensorAngleDeg, 0.0, 90.0,
       "std of the direction noise, deg (realistic)"},
      {"plant", "sensor_rate", &P::sensorRate, 0.0, 100.0,
       "std of the rate noise, rad/s (realistic)"},
  };
  return schema;
}

PendulumConfig PendulumConfig::load(const std::string& path) {
  return config::loadFile<PendulumConfig>(path);
}

void PendulumConfig::read(const config::Reader& root) {
  pendulumSchema().read(root, *this);
  root.finish();
  validate();
}

void PendulumConfig::write(std::ostream& os) const {
  config::Writer w;
  pendulumSchema().write(w, *this);
  w.write(os, "ommpc sim pendulum: the resolved configuration of this run");
}

void PendulumConfig::validate() const {
  pendulumSchema().validate(*this, "pendulum config");
  if (meridianRate <= wobble * wobbleRate)
    throw ConfigError(
        "pendulum config: reference.meridian_rate must exceed wobble * wobble_rate "
        "(the sweep must not reverse)");
}

// ---------------------------------------------------------------------------------------------

PendulumReference::PendulumReference(const models::Pendulum& model, const PendulumConfig& cfg)
    : model_(model),
      Om_(cfg.meridianRate),
      a_(cfg.wobble),
      nu_(cfg.wobbleRate),
      b_(cfg.swing),
      mu_(cfg.swingRate),
      duration_(cfg.duration) {}

// Defined for every t (the MPC's window looks past the end of the run).
void PendulumReference::sample(double t, Point& x, Input& u) const {
  const double phi = Om_ * t + a_ * std::sin(nu_ * t);
  const double dphi = Om_ + a_ * nu_ * std::cos(nu_ * t);
  const double ddphi = -a_ * nu_ * nu_ * std::sin(nu_ * t);
  const double psi = b_ * std::sin(mu_ * t);
  const double dpsi = b_ * mu_ * std::cos(mu_ * t);
  const double ddpsi = -b_ * mu_ * mu_ * std::sin(mu_ * t);
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d q = Rz * Eigen::Vector3d(std::sin(phi), 0.0, std::cos(phi));
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ(), m = Rz.col(1);
  const Eigen::Vector3d w = dpsi * e3 + dphi * m;
  const Eigen::Vector3d dw = ddpsi * e3 + ddphi * m + dphi * dpsi * e3.cross(m);
  x.get<"q">() = UnitVector3::fromUnitUnchecked(q);
  x.get<"w">() = w;
  u = model_.inputFor(q, dw);
}

int PendulumReference::polePasses() const {
  const double phiEnd = Om_ * duration_ + a_ * std::sin(nu_ * duration_);
  return 1 + static_cast<int>(std::floor(phiEnd / std::numbers::pi));
}

// ---------------------------------------------------------------------------------------------

PendulumPlant::PendulumPlant(const models::Pendulum& model, const PendulumConfig& cfg)
    : model_(model),
      realistic_(cfg.plant == "realistic"),
      substeps_(cfg.substeps),
      lag_(cfg.actuatorLag),
      latency_(cfg.latency),
      dist_(cfg.disturbance),
      sensorAngle_(cfg.sensorAngleDeg * kDeg),
      sensorRate_(cfg.sensorRate),
      rng_(cfg.seed),
      x_(model.manifold().identity()) {}

void PendulumPlant::reset(const Point& x, const Input& u) {
  model_.manifold().validate(x);
  x_ = x;
  ua_ = uc_ = u;
  t_ = 0.0;
  delay_ = control::CommandHistory<Input>(latency(), u);
}

void PendulumPlant::command(const Input& u) {
  ommpc::detail::requireFinite(u, "PendulumPlant::command");
  delay_.push(t_, u);
}

void PendulumPlant::advance(double dt) {
  const double h = dt / substeps_;
  std::normal_distribution<double> g(0.0, 1.0);
  // The disturbance is held over the control period: white at that rate, std dist_.
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  if (realistic_) d = Eigen::Vector3d(g(rng_), g(rng_), g(rng_)) * dist_;
  const double gamma = model_.gravityOverLength();
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  for (int s = 0; s < substeps_; ++s) {
    delay_.dropBefore(t_);
    uc_ = delay_.actingAt(t_);
    // The applied input over the substep: the command (ideal) or its first-order lag, exact.
    const bool lagged = realistic_ && lag_ > 0.0;
    const Input u0 = lagged ? ua_ : uc_;
    const Input u1 = lagged ? Input(uc_ + (ua_ - uc_) * std::exp(-h / lag_)) : uc_;
    const auto rate = [&](const Eigen::Vector3d& q, const Eigen::Vector3d& w, double f) {
      const Input u = u0 + f * (u1 - u0);  // the lag's chord: its error is O(h²/lag)
      Eigen::Matrix<double, 6, 1> r;
      r << w.cross(q), u + d - gamma * q.cross(e3);
      return r;
    };
    const Eigen::Vector3d q = x_.get<"q">().vector(), w = x_.get<"w">();
    const auto k1 = rate(q, w, 0.0);
    const auto k2 = rate(q + 0.5 * h * k1.head<3>(), w + 0.5 * h * k1.tail<3>(), 0.5);
    const auto k3 = rate(q + 0.5 * h * k2.head<3>(), w + 0.5 * h * k2.tail<3>(), 0.5);
    const auto k4 = rate(q + h * k3.head<3>(), w + h * k3.tail<3>(), 1.0);
    const Eigen::Matrix<double, 6, 1> step = (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4);
    x_.get<"q">() = UnitVector3::fromDirection(q + step.head<3>());
    x_.get<"w">() = w + step.tail<3>();
    ua_ = u1;
    t_ += h;
  }
}

PendulumPlant::Point PendulumPlant::estimate() {
  if (!realistic_) return x_;
  std::normal_distribution<double> g(0.0, 1.0);
  Point y = x_;
  const Eigen::Vector2d n(g(rng_) * sensorAngle_, g(rng_) * sensorAngle_);
  y.get<"q">() = model_.manifold().component<"q">().boxplus(x_.get<"q">(), n);
  y.get<"w">() += Eigen::Vector3d(g(rng_), g(rng_), g(rng_)) * sensorRate_;
  return y;
}

// ---------------------------------------------------------------------------------------------

void PendulumMetrics::sample(double /*t*/, const models::Pendulum::Point& x,
                             const models::Pendulum::Point& xr, const models::Pendulum::Input& u,
                             const models::Pendulum::Input& /*ur*/, std::span<double> out) const {
  const Eigen::Vector3d& q = x.get<"q">().vector();
  const Eigen::Vector3d& qr = xr.get<"q">().vector();
  out[0] = std::atan2(q.cross(qr).norm(), q.dot(qr)) / kDeg;
  out[1] = (x.get<"w">() - xr.get<"w">()).norm();
  out[2] = u.norm();
}

std::string PendulumMetrics::diverged(std::span<const double> row) const {
  for (double v : row)
    if (!std::isfinite(v)) return "a non-finite error";
  if (row[1] > 1e3) return "rate error above 1000 rad/s";
  return {};
}

// ---------------------------------------------------------------------------------------------

PendulumRun runPendulumSimulation(const PendulumConfig& cfg,
                                  const std::function<void(double)>& progress) {
  cfg.validate();
  const models::Pendulum model(cfg.gravityOverLength);
  const PendulumReference ref(model, cfg);

  OnManifoldMpc<models::Pendulum>::Settings ms;
  ms.horizon = cfg.horizon;
  ms.dt = cfg.dt;
  Eigen::Matrix<double, 5, 1> qd;
  qd << cfg.qAngle, cfg.qAngle, cfg.qRate, cfg.qRate, cfg.qRate;
  ms.Q = qd.asDiagonal();
  ms.P = cfg.terminalScale * ms.Q;
  ms.R = cfg.r * Eigen::Matrix3d::Identity();
  ms.uMin = Eigen::Vector3d::Constant(-cfg.accelMax);
  ms.uMax = Eigen::Vector3d::Constant(cfg.accelMax);
  ms.discretization =
      cfg.discretization == "euler" ? Discretization::Euler : Discretization::Midpoint;
  MpcController<models::Pendulum> ctrl(model, ms);

  PendulumPlant plant(model, cfg);
  models::Pendulum::Point x0 = model.manifold().identity(), xr0 = x0;
  models::Pendulum::Input u0;
  ref.sample(0.0, xr0, u0);
  // The start: q^d(0) turned by start_angle_deg about e₁ (q^d(0) = e₃), at rest.
  const Eigen::Vector3d q0 = Eigen::AngleAxisd(cfg.startAngleDeg * kDeg, Eigen::Vector3d::UnitX()) *
                             xr0.get<"q">().vector();
  x0.get<"q">() = UnitVector3::fromDirection(q0);
  x0.get<"w">().setZero();
  plant.reset(x0, models::Pendulum::Input::Zero());

  LoopOptions lo;
  lo.period = cfg.period;
  lo.duration = cfg.duration;
  lo.latencyCompensation = cfg.latencyCompensation;
  lo.progress = progress;
  PendulumRun run;
  run.loop = runClosedLoop(model, plant, ctrl, ref, PendulumMetrics{}, lo);
  run.loop.robot = "pendulum";
  run.loop.plant = cfg.plant;
  run.polePasses = ref.polePasses();

  const std::vector<double> err = run.loop.series("angle_err_deg");
  const std::vector<double> t = run.loop.series("t");
  std::size_t first = err.size();  // first sample of the final stretch at or below 1°
  while (first > 0 && err[first - 1] <= 1.0) --first;
  if (first < err.size() && !run.loop.diverged) {
    run.timeTo1Deg = t[first];
    run.errAfter1DegMeanDeg = run.loop.stats("angle_err_deg", run.timeTo1Deg).mean;
  }
  const LoopResult::Stats settled = run.loop.stats("angle_err_deg", cfg.settleTime);
  run.errAfterSettleMeanDeg = settled.mean;
  run.errAfterSettleMaxDeg = settled.max;
  run.loop.extra = {{"start_angle_deg", cfg.startAngleDeg},
                    {"gravity_over_length", cfg.gravityOverLength},
                    {"time_to_1deg_s", run.timeTo1Deg},
                    {"angle_err_after_1deg_mean_deg", run.errAfter1DegMeanDeg},
                    {"settle_time_s", cfg.settleTime},
                    {"angle_err_after_settle_mean_deg", run.errAfterSettleMeanDeg},
                    {"angle_err_after_settle_max_deg", run.errAfterSettleMaxDeg},
                    {"reference_pole_passes", static_cast<double>(run.polePasses)}};
  return run;
}

}  // namespace ommpc::sim
