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

Vec9 paperQab() {
  return models::paperStateWeight().diagonal();
}
Vec9 paperQc() {
  return (Vec9() << 100000, 100000, 25000, 80, 80, 80, 200, 200, 100).finished();
}

// The default weights: `ommpc tune --seeds 1,2` (3 sweeps, then 2 more from its result) on the
// realistic plant with the default model (rate-loop with the plant's rotor drag, N = 20,
// dt = 10 ms, 400 Hz, midpoint, about the plan), from the previous defaults, rounded to three
// digits, except the thrust weight: the search's 0.0478 made the thrust command chatter for at
// most 0.4 mm, and the previous 0.22 is kept (docs/tracking.md, "Weights").
Vec9 defaultQ() {
  return (Vec9() << 21400, 21400, 38400, 40.1, 40.1, 81.1, 162, 162, 114).finished();
}
Eigen::Vector4d defaultR() {
  return Eigen::Vector4d(0.22, 1.54, 1.54, 3.11);
}
Eigen::Vector4d defaultQInner() {
  return Eigen::Vector4d(0.217, 0.217, 0.217, 0.217);
}

}  // namespace

void QuadrotorMpcConfig::resolveWeights(const std::string& trajectory, Vec9& Q, Eigen::Vector4d& R,
                                        Vec9& P, Eigen::Vector4d* qIn) const {
  R = models::paperInputWeight().diagonal();
  if (qIn) *qIn = defaultQInner();
  if (weights == "custom") {
    Q = q;
    R = r;
    P = p;
    if (qIn) *qIn = qInner;
    return;
  }
  if (weights == "default") {
    Q = defaultQ();
    R = defaultR();
    P = Q;
    return;
  }
  // paper: its trajectory-(c) weights ("a higher position tracking accuracy") on the smooth
  // upright trajectories, its (a)/(b) weights on flips, steps, hover and files.
  const bool upright =
      trajectory == "accelerating-circle" || trajectory == "polynomial" || trajectory == "min-snap";
  const bool c = weights == "paper-c" || (weights == "paper" && upright);
  Q = c ? paperQc() : paperQab();
  P = Q;
}

void QuadrotorMpcConfig::validate() const {
  if (horizon < 1) throw ConfigError("mpc.horizon must be >= 1");
  if (!(dt > 0.0)) throw ConfigError("mpc.dt must be positive");
  if (!(rate == 0.0 || (rate >= 1.0 && rate <= 10000.0)))
    throw ConfigError("mpc.rate must be 0 (one solve per dt) or lie in [1, 10000] Hz");
  if (rate > 0.0 && period() > dt * (1.0 + 1e-9))
    throw ConfigError("mpc.rate: the control period 1/rate must not exceed mpc.dt");
  if (discretization != "euler" && discretization != "midpoint")
    throw ConfigError("mpc.discretization must be euler or midpoint");
  if (model != "auto" && model != "kinematic" && model != "rate-loop")
    throw ConfigError("mpc.model must be auto, kinematic or rate-loop");
  if (!(tauRate > 0.0 && tauThrust > 0.0))
    throw ConfigError("mpc.tau_rate and mpc.tau_thrust must be positive");
  if (!(tauYaw == 0.0 || (tauYaw >= 1e-3 && tauYaw <= 10.0)))
    throw ConfigError("mpc.tau_yaw must be 0 (= tau_rate) or lie in [0.001, 10] s");
  if (!(drag.allFinite() && (drag.array() >= 0.0).all()))
    throw ConfigError("mpc.drag must be finite and >= 0");
  if (drag.x() != drag.y())
    throw ConfigError("mpc.drag: the drag-aware reference needs d_x == d_y (got [" +
                      ::ommpc::detail::formatNumber(drag.x()) + ", " +
                      ::ommpc::detail::formatNumber(drag.y()) + ", " +
                      ::ommpc::detail::formatNumber(drag.z()) + "])");
  if (!(thrustMin < thrustMax)) throw ConfigError("mpc.thrust_min must be below mpc.thrust_max");
  if (!(rateMax > 0.0)) throw ConfigError("mpc.rate_max must be positive");
  if (iterations < 1 || iterations > 100) throw ConfigError("mpc.iterations must be in [1, 100]");
  if (linearize != "auto" && linearize != "reference" && linearize != "plan")
    throw ConfigError("mpc.linearize must be plan, reference or auto");
  if (iterations > 1 && linearize == "reference")
    throw ConfigError(
        "mpc.iterations > 1 iterates the linearization about the plan; it needs "
        "mpc.linearize: plan or auto, not reference");
  if (weights == "custom" &&
      ((q.array() <= 0.0).any() || (r.array() <= 0.0).any() || (p.array() <= 0.0).any())) {
    throw ConfigError("mpc.q, mpc.r and mpc.p must be positive with weights: custom");
  }
}

LinearizeAbout QuadrotorMpcConfig::linearizeAbout() const {
  if (linearize == "plan") return LinearizeAbout::Plan;
  if (linearize == "auto" && (iterations > 1 || constraints.anyState()))
    return LinearizeAbout::Plan;
  return LinearizeAbout::Reference;
}

void QuadrotorMpcConfig::read(const config::Reader& s) {
  s.get("horizon", horizon, 1, 400);
  s.get("dt", dt, 1e-4, 1.0);
  s.get("rate", rate, 0.0, 10000.0);
  s.get("discretization", discretization, {"euler", "midpoint"});
  s.get("model", model, {"auto", "kinematic", "rate-loop"});
  s.get("tau_rate", tauRate, 1e-3, 1.0);
  s.get("tau_thrust", tauThrust, 1e-3, 1.0);
  s.get("tau_yaw", tauYaw, 0.0, 10.0);
  if (s.isScalar("drag")) {
    std::string word;
    s.get("drag", word, {"auto"});
    dragAuto = true;
  } else if (s.get("drag", drag, 0.0, 100.0)) {
    dragAuto = false;
  }
  s.get("weights", weights, {"default", "paper", "paper-ab", "paper-c", "custom"});
  Eigen::VectorXd tmp;
  if (s.getVector("q", tmp, 9, 1e-9, 1e12)) q = tmp;
  if (s.getVector("r", tmp, 4, 1e-9, 1e12)) r = tmp;
  if (s.getVector("p", tmp, 9, 1e-9, 1e12)) p = tmp;
  if (s.getVector("q_inner", tmp, 4, 1e-9, 1e12)) qInner = tmp;
  s.get("defect", defect);
  s.get("latency_compensation", latencyCompensation);
  s.get("thrust_min", thrustMin, 0.0, 200.0);
  s.get("thrust_max", thrustMax, 0.1, 200.0);
  s.get("rate_max", rateMax, 0.1, 100.0);
  s.get("linearize", linearize, {"plan", "reference", "auto"});
  s.get("iterations", iterations, 1, 100);
  s.get("line_search", lineSearch);
  if (s.has("constraints")) constraints.read(s.child("constraints"));
  s.finish();
  validate();
}

void QuadrotorMpcConfig::write(config::Writer& w) const {
  w.set("horizon", horizon);
  w.set("dt", dt);
  w.set("rate", rate);
  w.set("discretization", discretization);
  w.set("model", model);
  w.set("tau_rate", tauRate);
  w.set("tau_thrust", tauThrust);
  w.set("tau_yaw", tauYaw);
  if (dragAuto)
    w.set("drag", "auto");
  else
    w.set("drag", drag);
  w.set("weights", weights);
  w.set("q", Eigen::VectorXd(q));
  w.set("r", Eigen::VectorXd(r));
  w.set("p", Eigen::VectorXd(p));
  w.set("q_inner", Eigen::VectorXd(qInner));
  w.set("defect", defect);
  w.set("latency_compensation", latencyCompensation);
  w.set("thrust_min", thrustMin);
  w.set("thrust_max", thrustMax);
  w.set("rate_max", rateMax);
  w.set("linearize", linearize);
  w.set("iterations", iterations);
  w.set("line_search", lineSearch);
  constraints.write(w.child("constraints"));
}

QuadrotorSimConfig QuadrotorSimConfig::load(const std::string& path) {
  QuadrotorSimConfig c;
  c.read(config::Reader::loadFile(path));
  return c;
}

void QuadrotorSimConfig::read(const config::Reader& root) {
  if (root.has("plant")) plantParams.read(root.child("plant"));
  if (root.has("mpc")) mpc.read(root.child("mpc"));
  if (root.has("sim")) {
    const config::Reader s = root.child("sim");
    std::string mode = toString(plant);
    if (s.get("plant", mode, {"ideal", "realistic"})) plant = parsePlantMode(mode);
    s.get("seed", seed);
    s.get("settle", settle, 0.0, 60.0);
    s.get("diverge_distance", divergeDistance, 0.01, 1e4);
    s.finish();
  }
  root.finish();
}

void QuadrotorSimConfig::write(std::ostream& os) const {
  config::Writer w;
  config::Writer& s = w.child("sim");
  s.set("plant", toString(plant));
  s.set("seed", seed);
  s.set("settle", settle);
  s.set("diverge_distance", divergeDistance);
  mpc.write(w.child("mpc"));
  plantParams.write(w.child("plant"));
  w.write(os, "ommpc sim quadrotor: the resolved configuration of this run");
}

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
