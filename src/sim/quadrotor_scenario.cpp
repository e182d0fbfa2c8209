#include "ommpc/sim/quadrotor_scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <sstream>
#include <utility>

#include "../util/text.hpp"
#include "closed_loop_util.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/control/ommpc_controller.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/flatness.hpp"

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

// The metric samples of a run of `duration` + `settle` seconds; ConfigError when there is none or
// more than kMaxRunSteps (checked before anything is allocated).
int metricTicks(const std::string& name, double duration, double settle) {
  const double n = std::ceil((duration + settle) / kMetricPeriod - 1e-9);
  if (!(n >= 1.0))
    throw ConfigError("the run has no control step: trajectory '" + name + "' lasts " +
                      config::Writer::formatDouble(duration) + " s and sim.settle is " +
                      config::Writer::formatDouble(settle) + " s");
  if (n > kMaxRunSteps)
    throw ConfigError("trajectory '" + name + "': a run of " +
                      config::Writer::formatDouble(duration + settle) +
                      " s is longer than the limit of " +
                      config::Writer::formatDouble(kMaxRunSteps * kMetricPeriod) +
                      " s (sim::kMaxRunSteps samples of 10 ms); shorten the trajectory");
  return static_cast<int>(n);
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

QuadrotorSummary runQuadrotorClosedLoop(const QuadrotorSimConfig& cfg,
                                        const reference::QuadrotorReference& ref,
                                        control::QuadrotorController& ctrl,
                                        std::vector<QuadrotorLogRow>* log,
                                        const std::function<void(double)>& progress,
                                        const PlantState* start) {
  using Clock = std::chrono::steady_clock;
  using Point = models::Quadrotor::Point;
  using Input = models::Quadrotor::Input;
  const auto wall0 = Clock::now();
  cfg.plantParams.validate();
  const models::Quadrotor& model = ref.model();
  const double gravity = model.params().gravity;
  ctrl.reset();

  QuadrotorPlant plant(cfg.plantParams, cfg.plant, cfg.seed);
  Point xd0;
  Input ud0;
  ref.sample(0.0, xd0, ud0);
  if (start)
    plant.reset(*start, ud0);
  else
    plant.reset(xd0, ud0);

  const double Tc = ctrl.period();
  if (!(Tc > 0.0)) throw ConfigError("controller " + ctrl.name() + ": period must be positive");
  const double T = ref.duration() + cfg.settle;
  const int ticks = metricTicks(ref.trajectory().name(), ref.duration(), cfg.settle);
  const double latency = cfg.plant == PlantMode::Realistic ? cfg.plantParams.latency : 0.0;
  const bool compensate = cfg.mpc.latencyCompensation && latency > 0.0;
  const bool own = ctrl.compensatesLatency();  // predicts its own state over the latency
  if (own) ctrl.setCommandLatency(compensate ? latency : 0.0);

  QuadrotorSummary s;
  s.trajectory = ref.trajectory().name();
  s.controller = ctrl.name();
  s.plant = toString(cfg.plant);
  std::vector<double> stepUs;
  stepUs.reserve(static_cast<std::size_t>(T / Tc) + 2);
  if (log) log->reserve(log->size() + static_cast<std::size_t>(ticks));
  detail::LatencyPredictor<models::Quadrotor> predictor(latency, ud0);
  double sumErr = 0, sumErr2 = 0, sumAtt = 0, rollInt = 0, pitchInt = 0;
  int samples = 0;
  long long calls = 0;
  control::ControlOutput out;
  out.u = ud0;
  double lastUs = 0.0;
  detail::ProgressThrottle tick(progress);
  const QuadrotorConstraintConfig& cons = cfg.mpc.constraints;
  const Eigen::Vector4d rateLimit = cons.rateLimit();
  Input lastCommand = Input::Zero();
  double lastCommandTime = 0.0;

  for (int k = 0; k < ticks; ++k) {
    const double t = k * kMetricPeriod;
    // ---- metrics on the true state at t
    const PlantState& ts = plant.trueState();
    Point xr;
    Input ur;
    ref.sample(t, xr, ur);
    const double pe = (ts.p - xr.get<"p">()).norm();
    const Eigen::Matrix3d Rt = ts.R.matrix();
    const Eigen::Matrix3d Rr = xr.get<"R">().matrix();
    const double ae = so3::logMatrix(Rr.transpose() * Rt).norm() * 180.0 / std::numbers::pi;
    if (!std::isfinite(pe) || pe > cfg.divergeDistance) {
      s.diverged = true;
      std::ostringstream msg;
      msg << "position error " << pe << " m at t = " << t << " s exceeds sim.diverge_distance";
      s.divergeReason = msg.str();
      break;
    }
    sumErr += pe;
    sumErr2 += pe * pe;
    sumAtt += ae;
    ++samples;
    s.posErrMax = std::max(s.posErrMax, pe);
    s.attErrMaxDeg = std::max(s.attErrMaxDeg, ae);
    const Input ua = plant.actualInput();
    s.maxThrustG = std::max(s.maxThrustG, ua[0] / gravity);
    s.maxRateDps = std::max(s.maxRateDps, ts.omega.norm() * 180.0 / std::numbers::pi);
    const Eigen::Vector3d w0 = ts.omega, pT = ts.p, vT = ts.v;  // ts changes with the plant
    const ConstraintMargins cm = constraintMargins(cons, ts.p, ts.v, Rt);
    s.maxTiltDeg = std::max(s.maxTiltDeg, cm.tiltDeg);
    s.maxSpeed = std::max(s.maxSpeed, cm.speed);
    s.minClearance = std::min(s.minClearance, cm.clearance);
    s.minFloorMargin = std::min(s.minFloorMargin, cm.floorMargin);
    s.geofenceExcess = std::max(s.geofenceExcess, cm.geofenceExcess);

    // ---- the controller's calls within this metric period, then the plant to its end
    const double tEnd = (k + 1) * kMetricPeriod;
    try {
      for (double tc = calls * Tc; tc < tEnd - 1e-12; tc = calls * Tc) {
        if (tc > plant.time() + 1e-12) plant.advance(tc - plant.time());
        const auto c0 = Clock::now();
        Point xh = plant.estimate();
        if (compensate && !own) xh = predictor.predict(model, xh, tc);
        out = ctrl.step(tc + (compensate && !own ? latency : 0.0), xh, ref);
        lastUs = std::chrono::duration<double, std::micro>(Clock::now() - c0).count();
        stepUs.push_back(lastUs);
        if (!out.ok) {
          ++s.solverFailures;
          if (s.firstFailure.empty()) {
            std::ostringstream msg;
            msg << "t = " << tc << " s: " << out.failure;
            s.firstFailure = msg.str();
          }
        }
        if (calls > 0 && tc > lastCommandTime) {
          for (int i = 0; i < 4; ++i)
            if (std::isfinite(rateLimit[i]))
              s.rateLimitRatio =
                  std::max(s.rateLimitRatio, std::abs(out.u[i] - lastCommand[i]) /
                                                 (rateLimit[i] * (tc - lastCommandTime)));
        }
        lastCommand = out.u;
        lastCommandTime = tc;
        plant.command(out.u);
        if (compensate && !own) predictor.issued(tc, out.u);
        ++calls;
      }
      if (tEnd > plant.time() + 1e-12) plant.advance(tEnd - plant.time());
    } catch (const Error& e) {
      s.diverged = true;
      s.divergeReason = e.what();
      break;
    }
    if (log) {
      QuadrotorLogRow row;
      row.t = t;
      row.p = pT;
      row.pRef = xr.get<"p">();
      row.v = vT;
      row.vRef = xr.get<"v">();
      row.omega = w0;
      row.q = Eigen::Quaterniond(Rt);
      row.qRef = xr.get<"R">().quaternion();
      row.u = out.u;
      row.uRef = ur;
      row.thrustActual = ua[0];
      row.posErr = pe;
      row.attErrDeg = ae;
      row.stepUs = lastUs;
      row.iterations = out.iterations;
      row.status = out.ok ? 0 : 1;
      if (cfg.logPrediction) ctrl.predictedPositions(row.predicted);
      log->push_back(std::move(row));
    }
    const Eigen::Vector3d w1 = plant.trueState().omega;
    rollInt += 0.5 * kMetricPeriod * (w0.x() + w1.x());
    pitchInt += 0.5 * kMetricPeriod * (w0.y() + w1.y());
    s.simTime = tEnd;
    tick(static_cast<double>(k) / ticks);
  }
  s.metricsEnd = samples > 0 ? (samples - 1) * kMetricPeriod : 0.0;
  s.trajectoryDuration = ref.duration();
  s.controlPeriod = Tc;
  {
    Point xe;
    Input ue;
    ref.sample(ref.duration(), xe, ue);
    s.finalReferenceSpeed = xe.get<"v">().norm();
  }
  if (samples > 0) {
    s.posErrMean = sumErr / samples;
    s.posErrRms = std::sqrt(sumErr2 / samples);
    s.attErrMeanDeg = sumAtt / samples;
  }
  s.rollTurnDeg = std::abs(rollInt) * 180.0 / std::numbers::pi;
  s.pitchTurnDeg = std::abs(pitchInt) * 180.0 / std::numbers::pi;
  s.stepUsMedian = detail::percentile(stepUs, 0.5);
  s.stepUsP99 = detail::percentile(stepUs, 0.99);
  s.stepUsMax = stepUs.empty() ? 0.0 : *std::max_element(stepUs.begin(), stepUs.end());
  s.wallTime = std::chrono::duration<double>(Clock::now() - wall0).count();
  tick.done();
  return s;
}

io::ColumnTable quadrotorLogTable(const std::vector<QuadrotorLogRow>& rows) {
  io::ColumnTable tab;
  const std::size_t n = rows.size();
  const auto col = [&](const char* name, const char* unit, auto get, bool integer = false) {
    io::Column& c = tab.add(name, unit, n, integer);
    for (const auto& r : rows) c.values.push_back(static_cast<double>(get(r)));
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
  col("solve_us", "us", [](const QuadrotorLogRow& r) { return r.stepUs; });
  col(
      "iterations", "", [](const QuadrotorLogRow& r) { return r.iterations; }, true);
  col(
      "status", "", [](const QuadrotorLogRow& r) { return r.status; }, true);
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
  o["step_us_median"] = s.stepUsMedian;
  o["step_us_p99"] = s.stepUsP99;
  o["step_us_max"] = s.stepUsMax;
  o["solver_failures"] = s.solverFailures;
  o["diverged"] = s.diverged;
  if (s.diverged) o["diverge_reason"] = s.divergeReason;
  o["sim_time_s"] = s.simTime;
  o["wall_time_s"] = s.wallTime;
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
