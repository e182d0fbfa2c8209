#include "ommpc/sim/quadrotor_scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <span>
#include <sstream>
#include <utility>

#include "../util/text.hpp"
#include "closed_loop_util.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/control/ommpc_controller.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/flatness.hpp"
#include "ommpc/sim/closed_loop.hpp"

namespace ommpc::sim {

namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;

}  // namespace

models::Quadrotor vehicleModel(const QuadrotorSimConfig& cfg) {
  models::QuadrotorParams vp;
  vp.thrustMin = cfg.mpc.thrustMin;
  vp.thrustMax = cfg.mpc.thrustMax;
  vp.rateMax = cfg.mpc.rateMax;
  vp.drag = cfg.modelDrag();
  return models::Quadrotor(vp);
}

Eigen::Vector3d QuadrotorSimConfig::modelDrag() const {
  if (!mpc.dragAuto) return mpc.drag;
  if (plant != PlantMode::Realistic) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d& d = plantParams.drag.linear;
  const double dxy = 0.5 * (d.x() + d.y());
  return Eigen::Vector3d(dxy, dxy, d.z());
}

reference::TrajectoryOptions trajectoryOptions(const QuadrotorSimConfig& cfg) {
  reference::TrajectoryOptions topt;
  topt.vehicle = vehicleModel(cfg).params();
  return topt;
}

namespace {

template <class MpcSettings>
void commonSettings(const QuadrotorMpcConfig& c, MpcSettings& ms) {
  ms.horizon = c.horizon;
  ms.dt = c.dt;
  ms.defect = c.defect ? DefectHandling::Exact : DefectHandling::Off;
  ms.discretization =
      c.discretization == "midpoint" ? Discretization::Midpoint : Discretization::Euler;
  ms.linearizeAbout = c.linearizeAbout();
  ms.sqp.maxIterations = c.iterations;
  ms.sqp.lineSearch = c.lineSearch;
  ms.uRateMax = c.constraints.rateLimit();
}

}  // namespace

control::QuadrotorControllerPtr makeOmmpcController(const QuadrotorSimConfig& cfg,
                                                    const models::Quadrotor& model,
                                                    const std::string& trajectory,
                                                    const std::string& name) {
  const QuadrotorMpcConfig& c = cfg.mpc;
  c.validate();
  Vec9 Q, P;
  Eigen::Vector4d R, qIn;
  c.resolveWeights(trajectory, Q, R, P, &qIn);
  if (c.resolvedModel(cfg.plant) == "rate-loop") {
    using Ctrl = control::OmmpcRateLoopController;
    const Ctrl::Model lagged(model, models::RateLoopParams{c.tauRate, c.tauThrust, c.tauYaw});
    Ctrl::Mpc::Settings ms;
    commonSettings(c, ms);
    Eigen::Matrix<double, 13, 1> q13, p13;
    q13 << Q, qIn;
    p13 << P, qIn;
    ms.Q = q13.asDiagonal();
    ms.P = p13.asDiagonal();
    ms.R = R.asDiagonal();
    ms.uMin = model.inputLowerBound();
    ms.uMax = model.inputUpperBound();
    ms.constraints = c.constraints.build<Ctrl::Model>();
    return std::make_unique<Ctrl>(lagged, ms, c.period(), name);
  }
  control::OmmpcController::Mpc::Settings ms;
  commonSettings(c, ms);
  ms.Q = Q.asDiagonal();
  ms.R = R.asDiagonal();
  ms.P = P.asDiagonal();
  ms.uMin = model.inputLowerBound();
  ms.uMax = model.inputUpperBound();
  ms.constraints = c.constraints.build<models::Quadrotor>();
  return std::make_unique<control::OmmpcController>(model, ms, c.period(), name);
}

namespace {

// The metric samples of a run of `duration` + `settle` seconds (checked before anything is
// allocated).
int metricTicks(const std::string& name, double duration, double settle) {
  return detail::runSamples(duration + settle, kMetricPeriod,
                            "trajectory '" + name + "' (" + config::Writer::formatDouble(duration) +
                                " s, sim.settle " + config::Writer::formatDouble(settle) + " s)",
                            "shorten the trajectory");
}

}  // namespace

QuadrotorSummary runQuadrotorSimulation(const QuadrotorSimConfig& cfg,
                                        const reference::TrajectoryPtr& trajectory,
                                        std::vector<QuadrotorLogRow>* log,
                                        const std::function<void(double)>& progress) {
  if (!trajectory) throw ConfigError("runQuadrotorSimulation: no trajectory");
  metricTicks(trajectory->name(), trajectory->duration(), cfg.settle);  // before the reference
  const models::Quadrotor model = vehicleModel(cfg);
  const reference::QuadrotorReference ref(trajectory, model);
  const control::QuadrotorControllerPtr ctrl = makeOmmpcController(cfg, model, trajectory->name());
  return runQuadrotorClosedLoop(cfg, ref, *ctrl, log, progress);
}

namespace {

using QPoint = models::Quadrotor::Point;
using QInput = models::Quadrotor::Input;

/// QuadrotorPlant as a Plant of the generic loop (closed_loop.hpp): its true state as the
/// model's point (its body rates are the rate part of actualInput()), its command latency on the
/// realistic plant.
class LoopPlant {
 public:
  LoopPlant(QuadrotorPlant& plant, double latency) : p_(plant), latency_(latency) {}
  void reset(const QPoint& x, const QInput& u) { p_.reset(x, u); }
  void command(const QInput& u) { p_.command(u); }
  void advance(double dt) { p_.advance(dt); }
  QPoint trueState() const { return p_.trueModelState(); }
  QPoint estimate() { return p_.estimate(); }
  QInput actualInput() const { return p_.actualInput(); }
  QInput appliedCommand() const { return p_.appliedCommand(); }
  double latency() const { return latency_; }

 private:
  QuadrotorPlant& p_;
  double latency_;
};
static_assert(Plant<LoopPlant, models::Quadrotor>);
static_assert(PlantWithAppliedCommand<LoopPlant, models::Quadrotor>);

/// Any controller of the comparison as a Controller of the generic loop; it samples the
/// flatness reference itself (ω̇ and the flat output, beyond x^d and u^d).
class LoopController final : public Controller<models::Quadrotor> {
 public:
  LoopController(control::QuadrotorController& c, const reference::QuadrotorReference& ref)
      : c_(c), ref_(ref) {}
  std::string name() const override { return c_.name(); }
  ControlOutput<models::Quadrotor> step(const Point& x, double t,
                                        const Reference<models::Quadrotor>&) override {
    control::ControlOutput o = c_.step(t, x, ref_);
    return {o.u, o.ok, o.iterations, o.ok ? 0 : 1, std::move(o.failure)};
  }
  void reset() override { c_.reset(); }
  bool compensatesLatency() const override { return c_.compensatesLatency(); }
  void setCommandLatency(double seconds) override { c_.setCommandLatency(seconds); }

 private:
  control::QuadrotorController& c_;
  const reference::QuadrotorReference& ref_;
};

class LoopReference final : public Reference<models::Quadrotor> {
 public:
  explicit LoopReference(const reference::QuadrotorReference& ref) : ref_(ref) {}
  void sample(double t, Point& x, Input& u) const override { ref_.sample(t, x, u); }
  double duration() const override { return ref_.duration(); }
  std::string name() const override { return ref_.trajectory().name(); }

 private:
  const reference::QuadrotorReference& ref_;
};

/// The quadrotor's scores of the true state per sample (the summary's and the log's columns).
struct QuadrotorMetrics {
  enum Column : std::size_t {
    kPos,
    kAtt,
    kThrust,
    kThrustG,
    kRate,
    kOmega,  // three
    kTilt = kOmega + 3,
    kSpeed,
    kClearance,
    kFloor,
    kGeofence,
  };
  double gravity = 9.81, divergeDistance = 5.0;
  const QuadrotorConstraintConfig* cons = nullptr;

  std::vector<std::string> columns() const {
    return {"pos_err",   "att_err_deg",  "thrust_actual",  "thrust_g", "rate_dps",
            "omega_x",   "omega_y",      "omega_z",        "tilt_deg", "speed",
            "clearance", "floor_margin", "geofence_excess"};
  }
  void sample(double, const QPoint& x, const QPoint& xr, const QInput& ua, const QInput&,
              std::span<double> out) const {
    const Eigen::Matrix3d Rt = x.get<"R">().matrix();
    const Eigen::Matrix3d Rr = xr.get<"R">().matrix();
    const Eigen::Vector3d w = ua.tail<3>();  // the true body rates
    out[kPos] = (x.get<"p">() - xr.get<"p">()).norm();
    out[kAtt] = so3::logMatrix(Rr.transpose() * Rt).norm() * 180.0 / std::numbers::pi;
    out[kThrust] = ua[0];
    out[kThrustG] = ua[0] / gravity;
    out[kRate] = w.norm() * 180.0 / std::numbers::pi;
    for (int i = 0; i < 3; ++i) out[kOmega + i] = w[i];
    const ConstraintMargins cm = constraintMargins(*cons, x.get<"p">(), x.get<"v">(), Rt);
    out[kTilt] = cm.tiltDeg;
    out[kSpeed] = cm.speed;
    out[kClearance] = cm.clearance;
    out[kFloor] = cm.floorMargin;
    out[kGeofence] = cm.geofenceExcess;
  }
  std::string diverged(std::span<const double> row) const {
    if (std::isfinite(row[kPos]) && row[kPos] <= divergeDistance) return {};
    std::ostringstream msg;
    msg << "position error " << row[kPos] << " m exceeds sim.diverge_distance";
    return msg.str();
  }
};
static_assert(Metrics<QuadrotorMetrics, models::Quadrotor>);

/// The summary of a run from its samples.
void summarize(const LoopResult& r, QuadrotorSummary& s) {
  using M = QuadrotorMetrics;
  static_cast<RunTotals&>(s) = r;
  const std::size_t n = r.rows();
  const int m0 = r.column("pos_err");
  const auto at = [&](std::size_t k, std::size_t c) { return r.at(k, m0 + static_cast<int>(c)); };
  double sumErr = 0, sumErr2 = 0, sumAtt = 0, rollInt = 0, pitchInt = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double pe = at(k, M::kPos), ae = at(k, M::kAtt);
    sumErr += pe;
    sumErr2 += pe * pe;
    sumAtt += ae;
    s.posErrMax = std::max(s.posErrMax, pe);
    s.attErrMaxDeg = std::max(s.attErrMaxDeg, ae);
    s.maxThrustG = std::max(s.maxThrustG, at(k, M::kThrustG));
    s.maxRateDps = std::max(s.maxRateDps, at(k, M::kRate));
    s.maxTiltDeg = std::max(s.maxTiltDeg, at(k, M::kTilt));
    s.maxSpeed = std::max(s.maxSpeed, at(k, M::kSpeed));
    s.minClearance = std::min(s.minClearance, at(k, M::kClearance));
    s.minFloorMargin = std::min(s.minFloorMargin, at(k, M::kFloor));
    s.geofenceExcess = std::max(s.geofenceExcess, at(k, M::kGeofence));
    // |∫ω dt| by the trapezoid over each completed sample period (the next sample, or the
    // state the run ended in).
    const bool last = k + 1 == n;
    if (last && r.endMetrics.empty()) continue;
    const double wx1 = last ? r.endMetrics[M::kOmega] : at(k + 1, M::kOmega);
    const double wy1 = last ? r.endMetrics[M::kOmega + 1] : at(k + 1, M::kOmega + 1);
    rollInt += 0.5 * kMetricPeriod * (at(k, M::kOmega) + wx1);
    pitchInt += 0.5 * kMetricPeriod * (at(k, M::kOmega + 1) + wy1);
  }
  s.metricsEnd = n > 0 ? static_cast<double>(n - 1) * kMetricPeriod : 0.0;
  if (n > 0) {
    s.posErrMean = sumErr / static_cast<double>(n);
    s.posErrRms = std::sqrt(sumErr2 / static_cast<double>(n));
    s.attErrMeanDeg = sumAtt / static_cast<double>(n);
  }
  s.rollTurnDeg = std::abs(rollInt) * 180.0 / std::numbers::pi;
  s.pitchTurnDeg = std::abs(pitchInt) * 180.0 / std::numbers::pi;
  s.rateLimitRatio = r.rateLimitRatio;
}

/// The samples as log rows (the CSV's columns are unchanged: quadrotorLogTable).
void appendLog(const LoopResult& r, std::vector<std::vector<Eigen::Vector3d>>& predicted,
               std::vector<QuadrotorLogRow>& log) {
  using M = QuadrotorMetrics;
  const auto col = [&](const char* name) { return r.require(name); };
  const int t = col("t"), m0 = col("pos_err"), p0 = col("p0"), v0 = col("v0"), R0 = col("R0"),
            rp0 = col("ref_p0"), rv0 = col("ref_v0"), rR0 = col("ref_R0"), u0 = col("u0"),
            ru0 = col("ref_u0"), us = col("step_us"), it = col("iterations"), st = col("status");
  const auto vec3 = [&](std::size_t k, int c) {
    return Eigen::Vector3d(r.at(k, c), r.at(k, c + 1), r.at(k, c + 2));
  };
  const auto vec4 = [&](std::size_t k, int c) {
    return Eigen::Vector4d(r.at(k, c), r.at(k, c + 1), r.at(k, c + 2), r.at(k, c + 3));
  };
  const auto quat = [&](std::size_t k, int c) {
    Eigen::Matrix3d R;
    for (int i = 0; i < 9; ++i) R.data()[i] = r.at(k, c + i);  // column-major (SO3::ambient)
    return Eigen::Quaterniond(R);
  };
  log.reserve(log.size() + r.rows());
  for (std::size_t k = 0; k < r.rows(); ++k) {
    QuadrotorLogRow row;
    row.t = r.at(k, t);
    row.p = vec3(k, p0);
    row.pRef = vec3(k, rp0);
    row.v = vec3(k, v0);
    row.vRef = vec3(k, rv0);
    row.omega = vec3(k, m0 + static_cast<int>(M::kOmega));
    row.q = quat(k, R0);
    row.qRef = quat(k, rR0);
    row.u = vec4(k, u0);
    row.uRef = vec4(k, ru0);
    row.thrustActual = r.at(k, m0 + static_cast<int>(M::kThrust));
    row.posErr = r.at(k, m0 + static_cast<int>(M::kPos));
    row.attErrDeg = r.at(k, m0 + static_cast<int>(M::kAtt));
    row.stepUs = r.at(k, us);
    row.iterations = static_cast<int>(r.at(k, it));
    row.status = static_cast<int>(r.at(k, st));
    if (k < predicted.size()) row.predicted = std::move(predicted[k]);
    log.push_back(std::move(row));
  }
}

}  // namespace

QuadrotorSummary runQuadrotorClosedLoop(const QuadrotorSimConfig& cfg,
                                        const reference::QuadrotorReference& ref,
                                        control::QuadrotorController& ctrl,
                                        std::vector<QuadrotorLogRow>* log,
                                        const std::function<void(double)>& progress,
                                        const PlantState* start) {
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  cfg.plantParams.validate();
  const models::Quadrotor& model = ref.model();
  metricTicks(ref.trajectory().name(), ref.duration(), cfg.settle);

  QuadrotorPlant plant(cfg.plantParams, cfg.plant, cfg.seed);
  QPoint xd0;
  QInput ud0;
  ref.sample(0.0, xd0, ud0);
  if (start)
    plant.reset(*start, ud0);
  else
    plant.reset(xd0, ud0);
  const double Tc = ctrl.period();
  if (!(Tc > 0.0)) throw ConfigError("controller " + ctrl.name() + ": period must be positive");

  // The generic loop (closed_loop.hpp): metrics and log every 10 ms, the controller at its rate.
  LoopPlant lp(plant, cfg.plant == PlantMode::Realistic ? cfg.plantParams.latency : 0.0);
  LoopController lc(ctrl, ref);
  const LoopReference lref(ref);
  const QuadrotorMetrics metrics{model.params().gravity, cfg.divergeDistance, &cfg.mpc.constraints};
  LoopOptions lo;
  lo.period = Tc;
  lo.samplePeriod = kMetricPeriod;
  lo.duration = ref.duration() + cfg.settle;
  lo.latencyCompensation = cfg.mpc.latencyCompensation;
  const Eigen::Vector4d rateLimit = cfg.mpc.constraints.rateLimit();
  lo.inputRateLimit.assign(rateLimit.data(), rateLimit.data() + 4);
  lo.progress = progress;
  std::vector<std::vector<Eigen::Vector3d>> predicted;
  if (log && cfg.logPrediction)
    lo.afterRow = [&](std::size_t) { ctrl.predictedPositions(predicted.emplace_back()); };
  const LoopResult r = runClosedLoop(model, lp, lc, lref, metrics, lo);

  QuadrotorSummary s;
  s.trajectory = ref.trajectory().name();
  s.controller = ctrl.name();
  s.plant = toString(cfg.plant);
  summarize(r, s);
  s.trajectoryDuration = ref.duration();
  s.controlPeriod = Tc;
  {
    QPoint xe;
    QInput ue;
    ref.sample(ref.duration(), xe, ue);
    s.finalReferenceSpeed = xe.get<"v">().norm();
  }
  if (log) appendLog(r, predicted, *log);
  s.wallTime = std::chrono::duration<double>(Clock::now() - wall0).count();
  return s;
}

io::ColumnTable quadrotorLogTable(const std::vector<QuadrotorLogRow>& rows) {
  io::ColumnTable tab;
  const auto col = [&](const char* name, const char* unit, auto get) {
    tab.addFrom(name, unit, rows, get);
  };
  const auto vec3 = [&](const std::string& name, const char* unit, auto get) {
    for (int i = 0; i < 3; ++i)
      col((name + "." + "xyz"[i]).c_str(), unit,
          [&](const QuadrotorLogRow& r) { return get(r)[i]; });
  };
  const auto quat = [&](const std::string& name, auto get) {
    col((name + ".qw").c_str(), "1", [&](const QuadrotorLogRow& r) { return get(r).w(); });
    col((name + ".qx").c_str(), "1", [&](const QuadrotorLogRow& r) { return get(r).x(); });
    col((name + ".qy").c_str(), "1", [&](const QuadrotorLogRow& r) { return get(r).y(); });
    col((name + ".qz").c_str(), "1", [&](const QuadrotorLogRow& r) { return get(r).z(); });
  };
  const auto input = [&](const std::string& name, auto get) {
    col((name + ".a_T").c_str(), "m/s^2", [&](const QuadrotorLogRow& r) { return get(r)[0]; });
    for (int i = 1; i < 4; ++i)
      col((name + ".w" + "xyz"[i - 1]).c_str(), "rad/s",
          [&](const QuadrotorLogRow& r) { return get(r)[i]; });
  };
  col("t", "s", [](const QuadrotorLogRow& r) { return r.t; });
  vec3("p", "m", [](const QuadrotorLogRow& r) { return r.p; });
  vec3("p_ref", "m", [](const QuadrotorLogRow& r) { return r.pRef; });
  vec3("v", "m/s", [](const QuadrotorLogRow& r) { return r.v; });
  vec3("v_ref", "m/s", [](const QuadrotorLogRow& r) { return r.vRef; });
  quat("R", [](const QuadrotorLogRow& r) { return r.q; });
  quat("R_ref", [](const QuadrotorLogRow& r) { return r.qRef; });
  vec3("omega", "rad/s", [](const QuadrotorLogRow& r) { return r.omega; });
  input("u", [](const QuadrotorLogRow& r) { return r.u; });
  input("u_ref", [](const QuadrotorLogRow& r) { return r.uRef; });
  col("thrust_actual", "m/s^2", [](const QuadrotorLogRow& r) { return r.thrustActual; });
  col("pos_err", "m", [](const QuadrotorLogRow& r) { return r.posErr; });
  col("att_err_deg", "deg", [](const QuadrotorLogRow& r) { return r.attErrDeg; });
  detail::addStepColumns(tab, rows);
  return tab;
}

void writeCsvLog(std::ostream& os, const std::vector<QuadrotorLogRow>& rows) {
  quadrotorLogTable(rows).writeCsv(os);
}

std::string quadrotorSummaryJson(const QuadrotorSummary& s) {
  nlohmann::ordered_json o;
  o["trajectory"] = s.trajectory;
  o["controller"] = s.controller;
  o["plant"] = s.plant;
  o["pos_err_mean_m"] = s.posErrMean;
  o["pos_err_rms_m"] = s.posErrRms;
  o["pos_err_max_m"] = s.posErrMax;
  o["att_err_mean_deg"] = s.attErrMeanDeg;
  o["att_err_max_deg"] = s.attErrMaxDeg;
  o["roll_turn_deg"] = s.rollTurnDeg;
  o["pitch_turn_deg"] = s.pitchTurnDeg;
  o["max_thrust_g"] = s.maxThrustG;
  o["max_rate_dps"] = s.maxRateDps;
  detail::writeTotals(o, s);
  o["metrics_span_s"] = {0.0, s.metricsEnd};
  o["trajectory_duration_s"] = s.trajectoryDuration;
  o["final_reference_speed_mps"] = s.finalReferenceSpeed;
  o["control_period_s"] = s.controlPeriod;
  o["max_tilt_deg"] = s.maxTiltDeg;
  o["max_speed_mps"] = s.maxSpeed;
  if (std::isfinite(s.minClearance)) o["min_clearance_m"] = s.minClearance;
  if (std::isfinite(s.minFloorMargin)) o["min_floor_margin_m"] = s.minFloorMargin;
  o["geofence_excess_m"] = s.geofenceExcess;
  o["rate_limit_ratio_max"] = s.rateLimitRatio;
  return o.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace ommpc::sim
