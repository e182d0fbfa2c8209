#include "ommpc/sim/ugv_scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <span>
#include <sstream>

#include "../util/text.hpp"
#include "closed_loop_util.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/models/ground_vehicle.hpp"
#include "ommpc/models/ground_vehicle_constraints.hpp"
#include "ommpc/models/instances.hpp"
#include "ommpc/reference/ground_vehicle_reference.hpp"
#include "ommpc/sim/closed_loop.hpp"
#include "ommpc/surfaces/analytic.hpp"
#include "ommpc/surfaces/grid.hpp"
#include "ommpc/surfaces/point_cloud.hpp"

namespace ommpc::sim {

std::shared_ptr<const SurfaceFunction> makeSurface(const std::string& name,
                                                   const SurfaceFileConfig& files) {
  const std::vector<std::string> names = surfaces::analyticSurfaceNames();
  if (std::find(names.begin(), names.end(), name) != names.end())
    return surfaces::makeAnalyticSurface(name);
  std::error_code ec;  // a name the file system refuses (too long) is not a file either
  if (!std::filesystem::is_regular_file(name, ec)) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw ConfigError("unknown surface '" + name + "': not a file, and not one of " + list +
                      ommpc::detail::didYouMean(name, names));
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

namespace {

using GvPoint = models::GroundVehicle::Point;
using GvInput = models::GroundVehicle::Input;

/// The constant-speed reference as a Reference of the generic loop.
class UgvReference final : public Reference<models::GroundVehicle> {
 public:
  UgvReference(const reference::GroundVehicleReference& ref, std::string name)
      : ref_(ref), name_(std::move(name)) {}
  void sample(double t, Point& x, Input& u) const override { ref_.sample(t, x, u); }
  double duration() const override { return ref_.duration(); }
  std::string name() const override { return name_; }

 private:
  const reference::GroundVehicleReference& ref_;
  std::string name_;
};

/// The ground vehicle's scores: 3-D position error, yaw error, speed error, |lateral offset|
/// along the reference heading's normal, |v_x ω_z|, and the actual speed.
struct UgvMetrics {
  double divergeDistance;
  std::vector<std::string> columns() const {
    return {"pos_err", "yaw_err_deg", "speed_err", "lane_offset", "lateral_accel", "speed"};
  }
  void sample(double, const GvPoint& x, const GvPoint& xr, const GvInput& ua, const GvInput& ur,
              std::span<double> out) const {
    out[0] = (x.get<"p">().position() - xr.get<"p">().position()).norm();
    out[1] = std::abs(wrapAngle(x.get<"R">().radians() - xr.get<"R">().radians())) * 180.0 /
             std::numbers::pi;
    out[2] = std::abs(ua[0] - ur[0]);
    out[3] = std::abs(models::LaneConstraint::offset(x, xr));
    out[4] = std::abs(ua[0] * ua[1]);
    out[5] = ua[0];
  }
  std::string diverged(std::span<const double> row) const {
    if (std::isfinite(row[0]) && row[0] <= divergeDistance) return {};
    std::ostringstream msg;
    msg << "position error " << row[0] << " m exceeds sim.diverge_distance";
    return msg.str();
  }
};
static_assert(Metrics<UgvMetrics, models::GroundVehicle>);
static_assert(Plant<UgvPlant, models::GroundVehicle>);

/// The generic log as the rows of writeUgvCsvLog (its columns and the figure are unchanged).
void appendUgvLog(const LoopResult& r, std::vector<UgvLogRow>& log) {
  const auto col = [&](const char* name) { return r.require(name); };
  const int t = col("t"), p0 = col("p0"), rp0 = col("ref_p0"), R0 = col("R0"), R1 = col("R1"),
            rR0 = col("ref_R0"), rR1 = col("ref_R1"), sp = col("speed"), u0 = col("u0"),
            ru0 = col("ref_u0"), pe = col("pos_err"), ye = col("yaw_err_deg"),
            se = col("speed_err"), us = col("step_us"), it = col("iterations"), st = col("status");
  log.reserve(log.size() + r.rows());
  for (std::size_t k = 0; k < r.rows(); ++k) {
    UgvLogRow row;
    row.t = r.at(k, t);
    row.p = Eigen::Vector3d(r.at(k, p0), r.at(k, p0 + 1), r.at(k, p0 + 2));
    row.pRef = Eigen::Vector3d(r.at(k, rp0), r.at(k, rp0 + 1), r.at(k, rp0 + 2));
    row.yaw = std::atan2(r.at(k, R1), r.at(k, R0));
    row.yawRef = std::atan2(r.at(k, rR1), r.at(k, rR0));
    row.speed = r.at(k, sp);
    row.u = Eigen::Vector2d(r.at(k, u0), r.at(k, u0 + 1));
    row.uRef = Eigen::Vector2d(r.at(k, ru0), r.at(k, ru0 + 1));
    row.posErr = r.at(k, pe);
    row.yawErrDeg = r.at(k, ye);
    row.speedErr = r.at(k, se);
    row.stepUs = r.at(k, us);
    row.iterations = static_cast<int>(r.at(k, it));
    row.status = static_cast<int>(r.at(k, st));
    log.push_back(row);
  }
}

}  // namespace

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

  using Point = models::GroundVehicle::Point;
  using Input = models::GroundVehicle::Input;
  OnManifoldMpc<models::GroundVehicle>::Settings ms;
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
  sim::MpcController<models::GroundVehicle> ctrl(model, ms);

  UgvPlant plant(cfg.plantParams, cfg.plant, cfg.seed, model);
  Point xd0 = model.manifold().identity();
  Input ud0 = Input::Zero();
  ref.sample(0.0, xd0, ud0);
  plant.reset(xd0, ud0);

  const double dt = cfg.mpc.dt;
  const double T = ref.duration() + cfg.settle;
  const int steps = detail::runSamples(
      T, dt,
      "path '" + path->name() + "' at sim.speed " + config::Writer::formatDouble(cfg.speed) +
          " m/s (" + config::Writer::formatDouble(ref.duration()) + " s, sim.settle " +
          config::Writer::formatDouble(cfg.settle) + " s)",
      "shorten the path, raise sim.speed or lower sim.loops");

  // The generic closed loop (closed_loop.hpp) with this robot's reference and metrics.
  const UgvReference gref(ref, path->name());
  LoopOptions lo;
  lo.period = dt;
  lo.duration = static_cast<double>(steps) * dt;
  lo.latencyCompensation = cfg.mpc.latencyCompensation;
  lo.progress = progress;
  const LoopResult r = runClosedLoop(model, plant, ctrl, gref, UgvMetrics{cfg.divergeDistance}, lo);

  UgvSummary s;
  s.surface = surfaceFn->name();
  s.path = path->name();
  s.plant = toString(cfg.plant);
  static_cast<RunTotals&>(s) = r;
  const LoopResult::Stats pos = r.stats("pos_err"), yaw = r.stats("yaw_err_deg");
  s.posErrMean = pos.mean;
  s.posErrMax = pos.max;
  s.yawErrMeanDeg = yaw.mean;
  s.yawErrMaxDeg = yaw.max;
  s.speedErrMean = r.stats("speed_err").mean;
  s.maxLaneOffset = r.stats("lane_offset").max;
  s.maxLateralAccel = r.stats("lateral_accel").max;
  if (log) appendUgvLog(r, *log);
  s.wallTime = std::chrono::duration<double>(Clock::now() - wall0).count();
  return s;
}

io::ColumnTable ugvLogTable(const std::vector<UgvLogRow>& rows) {
  io::ColumnTable tab;
  const auto col = [&](const char* name, const char* unit, auto get) {
    tab.addFrom(name, unit, rows, get);
  };

  col("t", "s", [](const UgvLogRow& r) { return r.t; });
  for (int i = 0; i < 3; ++i)
    col((std::string("p.") + "xyz"[i]).c_str(), "m", [i](const UgvLogRow& r) { return r.p[i]; });
  for (int i = 0; i < 3; ++i)
    col((std::string("p_ref.") + "xyz"[i]).c_str(), "m",
        [i](const UgvLogRow& r) { return r.pRef[i]; });
  col("yaw", "rad", [](const UgvLogRow& r) { return r.yaw; });
  col("yaw_ref", "rad", [](const UgvLogRow& r) { return r.yawRef; });
  col("speed", "m/s", [](const UgvLogRow& r) { return r.speed; });
  col("u.v_x", "m/s", [](const UgvLogRow& r) { return r.u[0]; });
  col("u.w_z", "rad/s", [](const UgvLogRow& r) { return r.u[1]; });
  col("u_ref.v_x", "m/s", [](const UgvLogRow& r) { return r.uRef[0]; });
  col("u_ref.w_z", "rad/s", [](const UgvLogRow& r) { return r.uRef[1]; });
  col("pos_err", "m", [](const UgvLogRow& r) { return r.posErr; });
  col("yaw_err_deg", "deg", [](const UgvLogRow& r) { return r.yawErrDeg; });
  col("speed_err", "m/s", [](const UgvLogRow& r) { return r.speedErr; });
  detail::addStepColumns(tab, rows);
  return tab;
}

void writeUgvCsvLog(std::ostream& os, const std::vector<UgvLogRow>& rows) {
  ugvLogTable(rows).writeCsv(os);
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
  detail::writeTotals(o, s);
  o["max_lane_offset_m"] = s.maxLaneOffset;
  o["max_lateral_accel_mps2"] = s.maxLateralAccel;
  return o.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace ommpc::sim
