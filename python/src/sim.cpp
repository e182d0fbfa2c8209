// ommpc.sim (compiled part): the closed loops of `ommpc sim quadrotor`, `ommpc sim ugv` and
// `ommpc compare`, configured by the same YAML reader as the command line. The Python wrappers
// (ommpc/sim.py) turn a config dict into that YAML document and parse the summaries.
#include <sstream>

#include "common.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/reference/flatness.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/compare.hpp"
#include "ommpc/sim/quadrotor_scenario.hpp"
#include "ommpc/sim/ugv_scenario.hpp"

namespace ommpc::py {

namespace {

template <class Config>
Config readConfig(const std::string& text, const std::string& name, const std::string& plant,
                  pyb::object seed) {
  Config cfg;
  if (!text.empty()) cfg.read(config::Reader::loadString(text, name));
  if (!plant.empty()) cfg.plant = sim::parsePlantMode(plant);
  if (!seed.is_none()) cfg.seed = seed.cast<std::uint64_t>();
  return cfg;
}

// Columns of a log: (k, w) arrays filled row by row.
class LogBuilder {
 public:
  explicit LogBuilder(pyb::ssize_t rows) : rows_(rows) {}
  double* column(const char* name, pyb::ssize_t width) {
    double* d;
    if (width == 1)
      d_[name] = newVector(rows_, &d);
    else
      d_[name] = newArray(rows_, width, &d);
    return d;
  }
  pyb::array_t<int> intColumn(const char* name, int** data) {
    pyb::array_t<int> a(rows_);
    *data = a.mutable_data();
    d_[name] = a;
    return a;
  }
  pyb::dict dict() { return d_; }

 private:
  pyb::ssize_t rows_;
  pyb::dict d_;
};

void put3(double* d, pyb::ssize_t i, const Eigen::Vector3d& v) {
  for (int c = 0; c < 3; ++c) d[3 * i + c] = v[c];
}
void put4(double* d, pyb::ssize_t i, const Eigen::Vector4d& v) {
  for (int c = 0; c < 4; ++c) d[4 * i + c] = v[c];
}
void putQ(double* d, pyb::ssize_t i, const Eigen::Quaterniond& q) {
  d[4 * i] = q.w();
  d[4 * i + 1] = q.x();
  d[4 * i + 2] = q.y();
  d[4 * i + 3] = q.z();
}

pyb::dict quadrotorLog(const std::vector<sim::QuadrotorLogRow>& rows) {
  const auto k = static_cast<pyb::ssize_t>(rows.size());
  LogBuilder b(k);
  double* t = b.column("t", 1);
  double* p = b.column("p", 3);
  double* pr = b.column("p_ref", 3);
  double* v = b.column("v", 3);
  double* vr = b.column("v_ref", 3);
  double* q = b.column("q", 4);
  double* qr = b.column("q_ref", 4);
  double* w = b.column("omega", 3);
  double* u = b.column("u", 4);
  double* ur = b.column("u_ref", 4);
  double* thr = b.column("thrust_actual", 1);
  double* pe = b.column("pos_err", 1);
  double* ae = b.column("att_err_deg", 1);
  double* su = b.column("solve_us", 1);
  int *it, *st;
  b.intColumn("iterations", &it);
  b.intColumn("status", &st);
  for (pyb::ssize_t i = 0; i < k; ++i) {
    const auto& r = rows[static_cast<std::size_t>(i)];
    t[i] = r.t;
    put3(p, i, r.p);
    put3(pr, i, r.pRef);
    put3(v, i, r.v);
    put3(vr, i, r.vRef);
    putQ(q, i, r.q);
    putQ(qr, i, r.qRef);
    put3(w, i, r.omega);
    put4(u, i, r.u);
    put4(ur, i, r.uRef);
    thr[i] = r.thrustActual;
    pe[i] = r.posErr;
    ae[i] = r.attErrDeg;
    su[i] = r.stepUs;
    it[i] = r.iterations;
    st[i] = r.status;
  }
  return b.dict();
}

pyb::dict ugvLog(const std::vector<sim::UgvLogRow>& rows) {
  const auto k = static_cast<pyb::ssize_t>(rows.size());
  LogBuilder b(k);
  double* t = b.column("t", 1);
  double* p = b.column("p", 3);
  double* pr = b.column("p_ref", 3);
  double* yaw = b.column("yaw", 1);
  double* yawr = b.column("yaw_ref", 1);
  double* sp = b.column("speed", 1);
  double* u = b.column("u", 2);
  double* ur = b.column("u_ref", 2);
  double* pe = b.column("pos_err", 1);
  double* ye = b.column("yaw_err_deg", 1);
  double* se = b.column("speed_err", 1);
  double* su = b.column("solve_us", 1);
  int *it, *st;
  b.intColumn("iterations", &it);
  b.intColumn("status", &st);
  for (pyb::ssize_t i = 0; i < k; ++i) {
    const auto& r = rows[static_cast<std::size_t>(i)];
    t[i] = r.t;
    put3(p, i, r.p);
    put3(pr, i, r.pRef);
    yaw[i] = r.yaw;
    yawr[i] = r.yawRef;
    sp[i] = r.speed;
    u[2 * i] = r.u[0];
    u[2 * i + 1] = r.u[1];
    ur[2 * i] = r.uRef[0];
    ur[2 * i + 1] = r.uRef[1];
    pe[i] = r.posErr;
    ye[i] = r.yawErrDeg;
    se[i] = r.speedErr;
    su[i] = r.stepUs;
    it[i] = r.iterations;
    st[i] = r.status;
  }
  return b.dict();
}

reference::TrajectoryPtr resolveTrajectory(pyb::handle trajectory,
                                           const reference::TrajectoryOptions& options) {
  if (pyb::isinstance<reference::Trajectory>(trajectory))
    return trajectory.cast<std::shared_ptr<reference::Trajectory>>();
  if (pyb::isinstance<pyb::str>(trajectory))
    return reference::makeTrajectory(trajectory.cast<std::string>(), options);
  throw pyb::type_error("trajectory: expected a name, a file or a reference.Trajectory, got " +
                        std::string(pyb::str(pyb::type::handle_of(trajectory).attr("__name__"))));
}

pyb::tuple simQuadrotor(pyb::handle trajectory, const std::string& configText,
                        const std::string& configName, const std::string& plant, pyb::object seed,
                        const std::string& waypointFile, bool wantLog) {
  const auto cfg = readConfig<sim::QuadrotorSimConfig>(configText, configName, plant, seed);
  reference::TrajectoryOptions topt = sim::trajectoryOptions(cfg);
  topt.waypointFile = waypointFile;
  const reference::TrajectoryPtr traj = resolveTrajectory(trajectory, topt);
  std::vector<sim::QuadrotorLogRow> log;
  std::string json;
  {
    pyb::gil_scoped_release release;
    const sim::QuadrotorSummary s =
        sim::runQuadrotorSimulation(cfg, traj, wantLog ? &log : nullptr);
    json = sim::quadrotorSummaryJson(s);
  }
  return pyb::make_tuple(json, wantLog ? pyb::object(quadrotorLog(log)) : pyb::none());
}

pyb::tuple simUgv(const std::string& surface, const std::string& path,
                  const std::string& configText, const std::string& configName,
                  const std::string& plant, pyb::object seed, bool wantLog) {
  const auto cfg = readConfig<sim::UgvSimConfig>(configText, configName, plant, seed);
  const auto surf = sim::makeSurface(surface, cfg.surfaceFiles);
  const auto p = sim::makeUgvPath(path);
  std::vector<sim::UgvLogRow> log;
  std::string json;
  {
    pyb::gil_scoped_release release;
    const sim::UgvSummary s = sim::runUgvSimulation(cfg, surf, p, wantLog ? &log : nullptr);
    json = sim::ugvSummaryJson(s);
  }
  return pyb::make_tuple(json, wantLog ? pyb::object(ugvLog(log)) : pyb::none());
}

pyb::list compare(pyb::list trajectories, const std::vector<std::string>& controllers,
                  const std::string& configText, const std::string& configName,
                  const std::string& plant, pyb::object seed, bool wantLog) {
  const auto cfg = readConfig<sim::QuadrotorSimConfig>(configText, configName, plant, seed);
  const std::vector<std::string> ctrls = sim::resolveComparisonControllers(controllers);
  const reference::TrajectoryOptions topt = sim::trajectoryOptions(cfg);
  const models::Quadrotor model = sim::vehicleModel(cfg);
  std::vector<reference::TrajectoryPtr> trajs;
  if (trajectories.empty())
    for (const auto& n : reference::trajectoryNames())
      trajs.push_back(reference::makeTrajectory(n, topt));
  for (pyb::handle t : trajectories) trajs.push_back(resolveTrajectory(t, topt));
  pyb::list out;
  for (const auto& traj : trajs) {
    std::unique_ptr<reference::QuadrotorReference> ref;
    {
      pyb::gil_scoped_release release;
      ref = std::make_unique<reference::QuadrotorReference>(traj, model);
    }
    for (const auto& name : ctrls) {
      std::vector<sim::QuadrotorLogRow> log;
      std::string json;
      {
        pyb::gil_scoped_release release;
        const auto ctrl = sim::makeComparisonController(name, cfg, model, traj->name());
        sim::ComparisonRow row;
        row.summary = sim::runQuadrotorClosedLoop(cfg, *ref, *ctrl, wantLog ? &log : nullptr);
        json = sim::comparisonJson(row);
      }
      out.append(pyb::make_tuple(json, wantLog ? pyb::object(quadrotorLog(log)) : pyb::none()));
    }
  }
  return out;
}

template <class Config>
std::string resolvedConfig(const std::string& text, const std::string& name) {
  const auto cfg = readConfig<Config>(text, name, "", pyb::none());
  std::ostringstream os;
  cfg.write(os);
  return os.str();
}

}  // namespace

void bindSim(pyb::module_& m) {
  m.def("_quadrotor", &simQuadrotor, pyb::arg("trajectory"), pyb::arg("config_text"),
        pyb::arg("config_name"), pyb::arg("plant"), pyb::arg("seed"), pyb::arg("waypoint_file"),
        pyb::arg("log"));
  m.def("_ugv", &simUgv, pyb::arg("surface"), pyb::arg("path"), pyb::arg("config_text"),
        pyb::arg("config_name"), pyb::arg("plant"), pyb::arg("seed"), pyb::arg("log"));
  m.def("_compare", &compare, pyb::arg("trajectories"), pyb::arg("controllers"),
        pyb::arg("config_text"), pyb::arg("config_name"), pyb::arg("plant"), pyb::arg("seed"),
        pyb::arg("log"));
  m.def("_resolved_quadrotor_config", &resolvedConfig<sim::QuadrotorSimConfig>,
        pyb::arg("config_text"), pyb::arg("config_name"));
  m.def("_resolved_ugv_config", &resolvedConfig<sim::UgvSimConfig>, pyb::arg("config_text"),
        pyb::arg("config_name"));
  m.def("controllers", &sim::comparisonControllers,
        "The controllers of ommpc.compare (the `ommpc compare` registry).");
}

}  // namespace ommpc::py
