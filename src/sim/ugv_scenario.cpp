#include "ommpc/sim/ugv_scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "closed_loop_util.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/models/ground_vehicle.hpp"
#include "ommpc/models/ground_vehicle_constraints.hpp"
#include "ommpc/models/instances.hpp"
#include "ommpc/reference/ground_vehicle_reference.hpp"
#include "ommpc/surfaces/analytic.hpp"
#include "ommpc/surfaces/grid.hpp"
#include "ommpc/surfaces/point_cloud.hpp"

namespace ommpc::sim {

void UgvMpcConfig::validate() const {
  if (horizon < 1) throw ConfigError("mpc.horizon must be >= 1");
  if (!(dt > 0.0)) throw ConfigError("mpc.dt must be positive");
  if (!(speedMin < speedMax)) throw ConfigError("mpc.speed_min must be below mpc.speed_max");
  if (!(yawRateMax > 0.0)) throw ConfigError("mpc.yaw_rate_max must be positive");
  if (!(laneHalfWidth >= 0.0 && lateralAccelMax >= 0.0))
    throw ConfigError("mpc.lane_half_width and mpc.lateral_accel_max must be >= 0 (0: none)");
  if (!(softWeight >= 0.0 && std::isfinite(softWeight)))
    throw ConfigError("mpc.constraint_soft_weight must be finite and >= 0 (0: hard)");
  if (linearize != "auto" && linearize != "reference" && linearize != "plan")
    throw ConfigError("mpc.linearize must be auto, reference or plan");
}

void UgvMpcConfig::read(const config::Reader& s) {
  s.get("horizon", horizon, 1, 1000);
  s.get("dt", dt, 1e-4, 1.0);
  s.get("q", q, 1e-9, 1e12);
  Eigen::VectorXd tmp;
  if (s.getVector("r", tmp, 2, 1e-9, 1e12)) r = tmp;
  s.get("p", p, 1e-9, 1e12);
  s.get("defect", defect);
  s.get("latency_compensation", latencyCompensation);
  s.get("speed_min", speedMin, -50.0, 50.0);
  s.get("speed_max", speedMax, -50.0, 50.0);
  s.get("yaw_rate_max", yawRateMax, 1e-3, 50.0);
  s.get("lane_half_width", laneHalfWidth, 0.0, 100.0);
  s.get("lateral_accel_max", lateralAccelMax, 0.0, 100.0);
  s.get("constraint_soft_weight", softWeight, 0.0, 1e12);
  s.get("linearize", linearize, {"auto", "reference", "plan"});
  if (!(speedMin < speedMax)) s.fail("speed_min", "must be below speed_max");
}

void UgvMpcConfig::write(config::Writer& w) const {
  w.set("horizon", horizon);
  w.set("dt", dt);
  w.set("q", q);
  w.set("r", Eigen::VectorXd(r));
  w.set("p", p);
  w.set("defect", defect);
  w.set("latency_compensation", latencyCompensation);
  w.set("speed_min", speedMin);
  w.set("speed_max", speedMax);
  w.set("yaw_rate_max", yawRateMax);
  w.set("lane_half_width", laneHalfWidth);
  w.set("lateral_accel_max", lateralAccelMax);
  w.set("constraint_soft_weight", softWeight);
  w.set("linearize", linearize);
}

void SurfaceFileConfig::read(const config::Reader& s) {
  s.get("pgm_scale", pgmScale, 1e-9, 1e6);
  s.get("pgm_offset", pgmOffset, -1e6, 1e6);
  Eigen::VectorXd o;
  if (s.getVector("pgm_origin", o, 2, -1e7, 1e7)) pgmOrigin = o;
  s.get("pgm_spacing", pgmSpacing, 1e-6, 1e6);
  s.get("fit_spacing", fitSpacing, 1e-3, 1e3);
}

void SurfaceFileConfig::write(config::Writer& w) const {
  w.set("pgm_scale", pgmScale);
  w.set("pgm_offset", pgmOffset);
  w.set("pgm_origin", Eigen::VectorXd(pgmOrigin));
  w.set("pgm_spacing", pgmSpacing);
  w.set("fit_spacing", fitSpacing);
}

UgvSimConfig UgvSimConfig::load(const std::string& path) {
  UgvSimConfig c;
  c.read(config::Reader::loadFile(path));
  return c;
}

void UgvSimConfig::read(const config::Reader& root) {
  if (root.has("plant")) plantParams.read(root.child("plant"));
  if (root.has("mpc")) mpc.read(root.child("mpc"));
  if (root.has("surface")) surfaceFiles.read(root.child("surface"));
  if (root.has("sim")) {
    const config::Reader s = root.child("sim");
    std::string mode = toString(plant);
    if (s.get("plant", mode, {"ideal", "realistic"})) plant = parsePlantMode(mode);
    s.get("seed", seed);
    s.get("speed", speed, kSpeedMin, kSpeedMax);
    s.get("loops", loops, 1, 100);
    s.get("settle", settle, 0.0, 60.0);
    s.get("diverge_distance", divergeDistance, 0.01, 1e4);
  }
  root.finish();
  mpc.validate();
}

void UgvSimConfig::write(std::ostream& os) const {
  config::Writer w;
  config::Writer& s = w.child("sim");
  s.set("plant", toString(plant));
  s.set("seed", seed);
  s.set("speed", speed);
  s.set("loops", loops);
  s.set("settle", settle);
  s.set("diverge_distance", divergeDistance);
  mpc.write(w.child("mpc"));
  surfaceFiles.write(w.child("surface"));
  plantParams.write(w.child("plant"));
  w.write(os, "ommpc sim ugv: the resolved configuration of this run");
}

std::shared_ptr<const SurfaceFunction> makeSurface(const std::string& name,
                                                   const SurfaceFileConfig& files) {
  const std::vector<std::string> names = surfaces::analyticSurfaceNames();
  if (std::find(names.begin(), names.end(), name) != names.end())
    return surfaces::makeAnalyticSurface(name);
  std::error_code ec;  // a name the file system refuses (too long) is not a file either
  if (!std::filesystem::is_regular_file(name, ec)) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw ConfigError("unknown surface '" + name + "': not a file, and not one of " + list);
  }
  std::string ext = std::filesystem::path(name).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".csv") return surfaces::loadGridSurfaceCsv(name);
  if (ext == ".pgm") {
    surfaces::PgmOptions o;
    o.scale = files.pgmScale;
    o.offset = files.pgmOffset;
    o.origin = files.pgmOrigin;
    o.dx = o.dy = files.pgmSpacing;
    return surfaces::loadGridSurfacePgm(name, o);
  }
  if (ext == ".ply" || ext == ".xyz" || ext == ".txt") {
    surfaces::GroundFitParams fp;
    fp.spacing = files.fitSpacing;
    return surfaces::fitGroundSurface(surfaces::loadPointCloud(name), fp, nullptr,
                                      std::filesystem::path(name).filename().string());
  }
  throw ConfigError(name + ": unknown surface file type '" + ext +
                    "' (elevation grids: .csv, .pgm; point clouds: .ply, .xyz)");
}

std::shared_ptr<const reference::Path2d> makeUgvPath(const std::string& name) {
  return reference::makePath(name);
}

UgvSummary runUgvSimulation(const UgvSimConfig& cfg,
                            const std::shared_ptr<const SurfaceFunction>& surfaceFn,
                            const std::shared_ptr<const reference::Path2d>& path,
                            std::vector<UgvLogRow>* log,
                            const std::function<void(double)>& progress) {
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  if (!surfaceFn || !path) throw ConfigError("runUgvSimulation: no surface or no path");
  cfg.mpc.validate();
  cfg.plantParams.validate();
  if (cfg.speed > cfg.mpc.speedMax)
    throw ConfigError(
        "sim.speed = " + config::Writer::formatDouble(cfg.speed) +
        " m/s exceeds mpc.speed_max = " + config::Writer::formatDouble(cfg.mpc.speedMax) +
        " m/s: the MPC could not follow the reference (raise mpc.speed_max or lower "
        "the speed)");

  const models::GroundVehicle model{Surface(surfaceFn)};
  reference::GroundVehicleReference::Options ro;
  ro.loops = cfg.loops;
  const reference::GroundVehicleReference ref(path, model, cfg.speed, ro);

  using Mpc = OnManifoldMpc<models::GroundVehicle>;
  using Point = models::GroundVehicle::Point;
  using Input = models::GroundVehicle::Input;
  Mpc::Settings ms;
  ms.horizon = cfg.mpc.horizon;
  ms.dt = cfg.mpc.dt;
  ms.Q = cfg.mpc.q.asDiagonal();
  ms.R = cfg.mpc.r.asDiagonal();
  ms.P = cfg.mpc.p.asDiagonal();
  ms.uMin = Input(cfg.mpc.speedMin, -cfg.mpc.yawRateMax);
  ms.uMax = Input(cfg.mpc.speedMax, cfg.mpc.yawRateMax);
  ms.defect = cfg.mpc.defect ? DefectHandling::Exact : DefectHandling::Off;
  {
    // The lane is soft (a disturbance may push the vehicle out of it); the lateral acceleration
    // is hard: its linearized rows always admit ω_z = 0, so it never makes a QP infeasible.
    if (cfg.mpc.laneHalfWidth > 0.0) {
      auto lane = std::make_shared<models::LaneConstraint>(cfg.mpc.laneHalfWidth);
      lane->l1 = cfg.mpc.softWeight;
      ms.constraints.push_back(lane);
    }
    if (cfg.mpc.lateralAccelMax > 0.0)
      ms.constraints.push_back(
          std::make_shared<models::LateralAccelerationConstraint>(cfg.mpc.lateralAccelMax));
    const bool plan =
        cfg.mpc.linearize == "plan" || (cfg.mpc.linearize == "auto" && cfg.mpc.laneHalfWidth > 0.0);
    ms.linearizeAbout = plan ? LinearizeAbout::Plan : LinearizeAbout::Reference;
  }
  Mpc mpc(model, ms);

  UgvPlant plant(cfg.plantParams, cfg.plant, cfg.seed, model);
  Point xd0 = model.manifold().identity();
  Input ud0 = Input::Zero();
  ref.sample(0.0, xd0, ud0);
  plant.reset(xd0, ud0);

  const double dt = cfg.mpc.dt;
  const double T = ref.duration() + cfg.settle;
  const double stepsNeeded = std::ceil(T / dt - 1e-9);
  if (!(stepsNeeded >= 1.0))
    throw ConfigError("the run has no control step: path '" + path->name() + "' at sim.speed " +
                      config::Writer::formatDouble(cfg.speed) + " m/s lasts " +
                      config::Writer::formatDouble(ref.duration()) + " s and sim.settle is " +
                      config::Writer::formatDouble(cfg.settle) + " s");
  if (stepsNeeded > kMaxRunSteps)
    throw ConfigError("the run would take " + config::Writer::formatDouble(stepsNeeded) +
                      " control steps, more than the limit of " +
                      config::Writer::formatDouble(kMaxRunSteps) +
                      " (sim::kMaxRunSteps): shorten the path, raise sim.speed or lower sim.loops");
  const int steps = static_cast<int>(stepsNeeded);
  const double latency = cfg.plant == PlantMode::Realistic ? cfg.plantParams.latency : 0.0;
  const bool compensate = cfg.mpc.latencyCompensation && latency > 0.0;
  detail::LatencyPredictor<models::GroundVehicle> predictor(latency, ud0);
  detail::ProgressThrottle tick(progress);

  UgvSummary s;
  s.surface = surfaceFn->name();
  s.path = path->name();
  s.plant = toString(cfg.plant);
  std::vector<double> stepUs;
  stepUs.reserve(static_cast<std::size_t>(steps));
  if (log) log->reserve(log->size() + static_cast<std::size_t>(steps));
  double sumErr = 0, sumYaw = 0, sumSpeed = 0;
  int samples = 0;
  Point xr = xd0;
  Input ur = ud0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    const Point xt = plant.trueState();
    ref.sample(t, xr, ur);
    const Eigen::Vector3d p3 = xt.get<"p">().position();
    const Eigen::Vector3d r3 = xr.get<"p">().position();
    const double pe = (p3 - r3).norm();
    const double ye =
        std::abs(wrapAngle(xt.get<"R">().radians() - xr.get<"R">().radians())) * 180.0 / M_PI;
    const double speed = plant.actualInput()[0];
    const double se = std::abs(speed - ur[0]);
    if (!std::isfinite(pe) || pe > cfg.divergeDistance) {
      s.diverged = true;
      std::ostringstream msg;
      msg << "position error " << pe << " m at t = " << t << " s exceeds sim.diverge_distance";
      s.divergeReason = msg.str();
      break;
    }
    sumErr += pe;
    sumYaw += ye;
    sumSpeed += se;
    ++samples;
    s.posErrMax = std::max(s.posErrMax, pe);
    s.yawErrMaxDeg = std::max(s.yawErrMaxDeg, ye);
    {
      const double psi = xr.get<"R">().radians();
      const Eigen::Vector2d nrm(-std::sin(psi), std::cos(psi));
      s.maxLaneOffset = std::max(s.maxLaneOffset, std::abs(nrm.dot((p3 - r3).head<2>())));
      const Input ua = plant.actualInput();
      s.maxLateralAccel = std::max(s.maxLateralAccel, std::abs(ua[0] * ua[1]));
    }

    const auto c0 = Clock::now();
    Mpc::Result const* res = nullptr;
    try {
      Point xh = plant.estimate();
      if (compensate) xh = predictor.predict(model, xh, t);
      res = &mpc.step(xh, t + (compensate ? latency : 0.0), ref);
    } catch (const DomainError& e) {
      s.diverged = true;
      s.divergeReason = std::string("left the surface's domain: ") + e.what();
      break;
    }
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - c0).count();
    stepUs.push_back(us);
    if (res->status != qp::Status::Solved) ++s.solverFailures;
    plant.command(res->u);
    if (compensate) predictor.issued(t, res->u);

    if (log) {
      UgvLogRow row;
      row.t = t;
      row.p = p3;
      row.pRef = r3;
      row.yaw = xt.get<"R">().radians();
      row.yawRef = xr.get<"R">().radians();
      row.speed = speed;
      row.u = res->u;
      row.uRef = ur;
      row.posErr = pe;
      row.yawErrDeg = ye;
      row.speedErr = se;
      row.stepUs = us;
      row.iterations = res->iterations;
      row.status = static_cast<int>(res->status);
      log->push_back(row);
    }
    try {
      plant.advance(dt);
    } catch (const Error& e) {
      s.diverged = true;
      s.divergeReason = e.what();
      break;
    }
    s.simTime = (k + 1) * dt;
    tick(static_cast<double>(k) / steps);
  }
  if (samples > 0) {
    s.posErrMean = sumErr / samples;
    s.yawErrMeanDeg = sumYaw / samples;
    s.speedErrMean = sumSpeed / samples;
  }
  s.stepUsMedian = detail::percentile(stepUs, 0.5);
  s.stepUsP99 = detail::percentile(stepUs, 0.99);
  s.stepUsMax = stepUs.empty() ? 0.0 : *std::max_element(stepUs.begin(), stepUs.end());
  s.wallTime = std::chrono::duration<double>(Clock::now() - wall0).count();
  tick.done();
  return s;
}

void writeUgvCsvLog(std::ostream& os, const std::vector<UgvLogRow>& rows) {
  os << "t,p.x,p.y,p.z,p_ref.x,p_ref.y,p_ref.z,yaw,yaw_ref,speed,u.v_x,u.w_z,u_ref.v_x,u_ref.w_z,"
        "pos_err,yaw_err_deg,speed_err,solve_us,iterations,status\n";
  os << std::setprecision(9);
  for (const auto& r : rows) {
    os << r.t << ',' << r.p.x() << ',' << r.p.y() << ',' << r.p.z() << ',' << r.pRef.x() << ','
       << r.pRef.y() << ',' << r.pRef.z() << ',' << r.yaw << ',' << r.yawRef << ',' << r.speed
       << ',' << r.u[0] << ',' << r.u[1] << ',' << r.uRef[0] << ',' << r.uRef[1] << ',' << r.posErr
       << ',' << r.yawErrDeg << ',' << r.speedErr << ',' << r.stepUs << ',' << r.iterations << ','
       << r.status << '\n';
  }
}

std::string ugvSummaryJson(const UgvSummary& s) {
  nlohmann::ordered_json o;
  o["surface"] = s.surface;
  o["path"] = s.path;
  o["plant"] = s.plant;
  o["pos_err_mean_m"] = s.posErrMean;
  o["pos_err_max_m"] = s.posErrMax;
  o["yaw_err_mean_deg"] = s.yawErrMeanDeg;
  o["yaw_err_max_deg"] = s.yawErrMaxDeg;
  o["speed_err_mean_mps"] = s.speedErrMean;
  o["step_us_median"] = s.stepUsMedian;
  o["step_us_p99"] = s.stepUsP99;
  o["step_us_max"] = s.stepUsMax;
  o["solver_failures"] = s.solverFailures;
  o["diverged"] = s.diverged;
  if (s.diverged) o["diverge_reason"] = s.divergeReason;
  o["sim_time_s"] = s.simTime;
  o["wall_time_s"] = s.wallTime;
  o["max_lane_offset_m"] = s.maxLaneOffset;
  o["max_lateral_accel_mps2"] = s.maxLateralAccel;
  return o.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace ommpc::sim
