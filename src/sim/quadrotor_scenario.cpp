#include "ommpc/sim/quadrotor_scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/mpc/controller.hpp"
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

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v.back();
}

}  // namespace

void QuadrotorMpcConfig::resolveWeights(const std::string& trajectory, Vec9& Q, Eigen::Vector4d& R,
                                        Vec9& P) const {
  R = models::paperInputWeight().diagonal();
  if (weights == "custom") {
    Q = q;
    R = r;
    P = p;
    return;
  }
  const bool c = weights == "paper-c" || (weights == "auto" && trajectory == "accelerating-circle");
  Q = c ? paperQc() : paperQab();
  P = Q;
}

void QuadrotorMpcConfig::validate() const {
  if (horizon < 1) throw ConfigError("mpc.horizon must be >= 1");
  if (!(dt > 0.0)) throw ConfigError("mpc.dt must be positive");
  if (!(thrustMin < thrustMax)) throw ConfigError("mpc.thrust_min must be below mpc.thrust_max");
  if (!(rateMax > 0.0)) throw ConfigError("mpc.rate_max must be positive");
  if (weights == "custom" &&
      ((q.array() <= 0.0).any() || (r.array() <= 0.0).any() || (p.array() <= 0.0).any())) {
    throw ConfigError("mpc.q, mpc.r and mpc.p must be positive with weights: custom");
  }
}

void QuadrotorMpcConfig::read(const config::Reader& s) {
  s.get("horizon", horizon, 1, 400);
  s.get("dt", dt, 1e-4, 1.0);
  s.get("weights", weights, {"auto", "paper-ab", "paper-c", "custom"});
  Eigen::VectorXd tmp;
  if (s.getVector("q", tmp, 9, 1e-9, 1e12)) q = tmp;
  if (s.getVector("r", tmp, 4, 1e-9, 1e12)) r = tmp;
  if (s.getVector("p", tmp, 9, 1e-9, 1e12)) p = tmp;
  s.get("defect", defect);
  s.get("latency_compensation", latencyCompensation);
  s.get("thrust_min", thrustMin, 0.0, 200.0);
  s.get("thrust_max", thrustMax, 0.1, 200.0);
  s.get("rate_max", rateMax, 0.1, 100.0);
  s.finish();
  validate();
}

void QuadrotorMpcConfig::write(config::Writer& w) const {
  w.set("horizon", horizon);
  w.set("dt", dt);
  w.set("weights", weights);
  w.set("q", Eigen::VectorXd(q));
  w.set("r", Eigen::VectorXd(r));
  w.set("p", Eigen::VectorXd(p));
  w.set("defect", defect);
  w.set("latency_compensation", latencyCompensation);
  w.set("thrust_min", thrustMin);
  w.set("thrust_max", thrustMax);
  w.set("rate_max", rateMax);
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

QuadrotorSummary runQuadrotorSimulation(const QuadrotorSimConfig& cfg,
                                        const reference::TrajectoryPtr& trajectory,
                                        std::vector<QuadrotorLogRow>* log,
                                        const std::function<void(double)>& progress) {
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  if (!trajectory) throw ConfigError("runQuadrotorSimulation: no trajectory");
  cfg.mpc.validate();
  cfg.plantParams.validate();

  models::QuadrotorParams vp;
  vp.thrustMin = cfg.mpc.thrustMin;
  vp.thrustMax = cfg.mpc.thrustMax;
  vp.rateMax = cfg.mpc.rateMax;
  const models::Quadrotor model(vp);
  const reference::QuadrotorReference ref(trajectory, model);

  using Mpc = OnManifoldMpc<models::Quadrotor>;
  using Point = models::Quadrotor::Point;
  using Input = models::Quadrotor::Input;
  Mpc::Settings ms;
  ms.horizon = cfg.mpc.horizon;
  ms.dt = cfg.mpc.dt;
  Vec9 Q, P;
  Eigen::Vector4d R;
  cfg.mpc.resolveWeights(trajectory->name(), Q, R, P);
  ms.Q = Q.asDiagonal();
  ms.R = R.asDiagonal();
  ms.P = P.asDiagonal();
  ms.uMin = model.inputLowerBound();
  ms.uMax = model.inputUpperBound();
  ms.defect = cfg.mpc.defect ? DefectHandling::Exact : DefectHandling::Off;
  Mpc mpc(model, ms);

  QuadrotorPlant plant(cfg.plantParams, cfg.plant, cfg.seed);
  Point xd0;
  Input ud0;
  ref.sample(0.0, xd0, ud0);
  plant.reset(xd0, ud0);

  const double dt = cfg.mpc.dt;
  const double T = trajectory->duration() + cfg.settle;
  const int steps = static_cast<int>(std::ceil(T / dt - 1e-9));
  const double latency = cfg.plant == PlantMode::Realistic ? cfg.plantParams.latency : 0.0;
  const bool compensate = cfg.mpc.latencyCompensation && latency > 0.0;

  QuadrotorSummary s;
  s.trajectory = trajectory->name();
  s.plant = toString(cfg.plant);
  std::vector<double> stepUs;
  stepUs.reserve(static_cast<std::size_t>(steps));
  if (log) log->reserve(log->size() + static_cast<std::size_t>(steps));
  // Commands still in flight (issued within the last `latency` seconds): time and value.
  std::deque<std::pair<double, Input>> inflight;
  double sumErr = 0, sumErr2 = 0, sumAtt = 0, rollInt = 0, pitchInt = 0;
  int samples = 0;
  auto lastProgress = Clock::now();
  const auto refCall = [&](double t, Point& x, Input& u) { ref.sample(t, x, u); };

  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    // ---- metrics on the true state at t
    const PlantState& ts = plant.trueState();
    Point xr;
    Input ur;
    ref.sample(t, xr, ur);
    const double pe = (ts.p - xr.get<"p">()).norm();
    const Eigen::Matrix3d Rt = ts.R.matrix();
    const Eigen::Matrix3d Rr = xr.get<"R">().matrix();
    const double ae = so3::logMatrix(Rr.transpose() * Rt).norm() * 180.0 / M_PI;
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
    s.maxThrustG = std::max(s.maxThrustG, ua[0] / vp.gravity);
    s.maxRateDps = std::max(s.maxRateDps, ts.omega.norm() * 180.0 / M_PI);

    // ---- control
    const auto c0 = Clock::now();
    Point xh = plant.estimate();
    if (compensate) {
      // Command i acts on [t_i + L, t_{i+1} + L); drop those that stopped acting before t.
      while (inflight.size() > 1 && inflight[1].first + latency <= t + 1e-12) inflight.pop_front();
      double tau = t;
      while (tau < t + latency - 1e-12) {
        std::size_t j = 0;
        bool any = false;
        for (std::size_t i = 0; i < inflight.size(); ++i) {
          if (inflight[i].first + latency <= tau + 1e-12) {
            j = i;
            any = true;
          }
        }
        const Input& ui = any ? inflight[j].second : ud0;
        double next = t + latency;
        const std::size_t nj = any ? j + 1 : 0;
        if (nj < inflight.size()) next = std::min(next, inflight[nj].first + latency);
        const double h = next - tau;
        xh = model.manifold().oplus(xh, h * model.flow(xh, ui));
        tau = next;
      }
    }
    const Mpc::Result& res = mpc.step(xh, t + (compensate ? latency : 0.0), refCall);
    const auto c1 = Clock::now();
    const double us = std::chrono::duration<double, std::micro>(c1 - c0).count();
    stepUs.push_back(us);
    if (res.status != qp::Status::Solved) ++s.solverFailures;
    plant.command(res.u);
    if (compensate) inflight.emplace_back(t, res.u);

    if (log) {
      QuadrotorLogRow row;
      row.t = t;
      row.p = ts.p;
      row.pRef = xr.get<"p">();
      row.v = ts.v;
      row.vRef = xr.get<"v">();
      row.omega = ts.omega;
      row.q = ts.R.quaternion();
      row.qRef = xr.get<"R">().quaternion();
      row.u = res.u;
      row.uRef = ur;
      row.thrustActual = ua[0];
      row.posErr = pe;
      row.attErrDeg = ae;
      row.stepUs = us;
      row.iterations = res.iterations;
      row.status = static_cast<int>(res.status);
      log->push_back(row);
    }

    // ---- plant over one control period; body-frame rotation covered
    const Eigen::Vector3d w0 = ts.omega;
    try {
      plant.advance(dt);
    } catch (const Error& e) {
      s.diverged = true;
      s.divergeReason = e.what();
      break;
    }
    const Eigen::Vector3d w1 = plant.trueState().omega;
    rollInt += 0.5 * dt * (w0.x() + w1.x());
    pitchInt += 0.5 * dt * (w0.y() + w1.y());
    s.simTime = (k + 1) * dt;

    if (progress && (k % 50 == 0)) {
      const auto now = Clock::now();
      if (now - lastProgress > std::chrono::milliseconds(200)) {
        progress(static_cast<double>(k) / steps);
        lastProgress = now;
      }
    }
  }
  if (samples > 0) {
    s.posErrMean = sumErr / samples;
    s.posErrRms = std::sqrt(sumErr2 / samples);
    s.attErrMeanDeg = sumAtt / samples;
  }
  s.rollTurnDeg = std::abs(rollInt) * 180.0 / M_PI;
  s.pitchTurnDeg = std::abs(pitchInt) * 180.0 / M_PI;
  s.stepUsMedian = percentile(stepUs, 0.5);
  s.stepUsP99 = percentile(stepUs, 0.99);
  s.stepUsMax = stepUs.empty() ? 0.0 : *std::max_element(stepUs.begin(), stepUs.end());
  s.wallTime = std::chrono::duration<double>(Clock::now() - wall0).count();
  if (progress) progress(1.0);
  return s;
}

void writeCsvLog(std::ostream& os, const std::vector<QuadrotorLogRow>& rows) {
  os << "t,p.x,p.y,p.z,p_ref.x,p_ref.y,p_ref.z,v.x,v.y,v.z,v_ref.x,v_ref.y,v_ref.z,"
        "R.qw,R.qx,R.qy,R.qz,R_ref.qw,R_ref.qx,R_ref.qy,R_ref.qz,omega.x,omega.y,omega.z,"
        "u.a_T,u.wx,u.wy,u.wz,u_ref.a_T,u_ref.wx,u_ref.wy,u_ref.wz,thrust_actual,pos_err,"
        "att_err_deg,solve_us,iterations,status\n";
  os << std::setprecision(9);
  const auto v3 = [&](const Eigen::Vector3d& v) {
    os << ',' << v.x() << ',' << v.y() << ',' << v.z();
  };
  const auto q4 = [&](const Eigen::Quaterniond& q) {
    os << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z();
  };
  const auto u4 = [&](const Eigen::Vector4d& u) {
    os << ',' << u[0] << ',' << u[1] << ',' << u[2] << ',' << u[3];
  };
  for (const auto& r : rows) {
    os << r.t;
    v3(r.p);
    v3(r.pRef);
    v3(r.v);
    v3(r.vRef);
    q4(r.q);
    q4(r.qRef);
    v3(r.omega);
    u4(r.u);
    u4(r.uRef);
    os << ',' << r.thrustActual << ',' << r.posErr << ',' << r.attErrDeg << ',' << r.stepUs << ','
       << r.iterations << ',' << r.status << '\n';
  }
}

std::string quadrotorSummaryJson(const QuadrotorSummary& s) {
  std::ostringstream o;
  o << std::setprecision(6);
  o << "{\"trajectory\": \"" << s.trajectory << "\", \"plant\": \"" << s.plant << "\""
    << ", \"pos_err_mean_m\": " << s.posErrMean << ", \"pos_err_rms_m\": " << s.posErrRms
    << ", \"pos_err_max_m\": " << s.posErrMax << ", \"att_err_mean_deg\": " << s.attErrMeanDeg
    << ", \"att_err_max_deg\": " << s.attErrMaxDeg << ", \"roll_turn_deg\": " << s.rollTurnDeg
    << ", \"pitch_turn_deg\": " << s.pitchTurnDeg << ", \"max_thrust_g\": " << s.maxThrustG
    << ", \"max_rate_dps\": " << s.maxRateDps << ", \"step_us_median\": " << s.stepUsMedian
    << ", \"step_us_p99\": " << s.stepUsP99 << ", \"step_us_max\": " << s.stepUsMax
    << ", \"solver_failures\": " << s.solverFailures
    << ", \"diverged\": " << (s.diverged ? "true" : "false") << ", \"sim_time_s\": " << s.simTime
    << ", \"wall_time_s\": " << s.wallTime << "}";
  return o.str();
}

}  // namespace ommpc::sim
