// ommpc.sim (compiled part): `ommpc sim pendulum` and `ommpc sim slung-load`, the generic closed
// loop (sim/closed_loop.hpp) of the robots of the generic-robot work.
#include "common.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/sim/pendulum.hpp"
#include "ommpc/sim/slung_load.hpp"

namespace ommpc::py {

namespace {

template <class Config>
Config readRobotConfig(const std::string& text, const std::string& name, const std::string& plant,
                       pyb::object seed) {
  Config cfg;
  if (!text.empty()) cfg.read(config::Reader::loadString(text, name));
  if (!plant.empty()) cfg.plant = plant;
  if (!seed.is_none()) cfg.seed = seed.cast<std::uint64_t>();
  cfg.validate();
  return cfg;
}

// The loop's log: one array (k,) per column.
pyb::dict loopLog(const sim::LoopResult& r) {
  pyb::dict d;
  const std::size_t n = r.columns.size(), k = r.rows();
  for (std::size_t c = 0; c < n; ++c) {
    double* data;
    auto a = newVector(static_cast<pyb::ssize_t>(k), &data);
    for (std::size_t i = 0; i < k; ++i) data[i] = r.values[i * n + c];
    d[pyb::str(r.columns[c])] = a;
  }
  return d;
}

pyb::tuple simPendulum(const std::string& text, const std::string& name, const std::string& plant,
                       pyb::object seed, pyb::object startAngle, bool wantLog) {
  auto cfg = readRobotConfig<sim::PendulumConfig>(text, name, plant, seed);
  if (!startAngle.is_none()) {
    cfg.startAngleDeg = startAngle.cast<double>();
    cfg.validate();
  }
  std::unique_ptr<sim::PendulumRun> run;
  std::string json;
  {
    pyb::gil_scoped_release release;
    run = std::make_unique<sim::PendulumRun>(sim::runPendulumSimulation(cfg));
    json = sim::loopSummaryJson(run->loop);
  }
  return pyb::make_tuple(json, wantLog ? pyb::object(loopLog(run->loop)) : pyb::none());
}

pyb::list simSlungLoad(const std::vector<std::string>& controllers, const std::string& text,
                       const std::string& name, const std::string& plant, pyb::object seed,
                       const std::string& trajectory, bool wantLog) {
  auto cfg = readRobotConfig<sim::SlungLoadConfig>(text, name, plant, seed);
  if (!trajectory.empty()) {
    cfg.trajectory = trajectory;
    cfg.validate();
  }
  const std::vector<std::string> names =
      controllers.empty() ? sim::slungLoadControllers() : controllers;
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (names[i] == names[j])
        throw ConfigError("controllers: '" + names[i] +
                          "' is given twice (each controller runs once)");
  pyb::list out;
  for (const auto& c : names) {
    std::unique_ptr<sim::SlungLoadRun> run;
    std::string json;
    {
      pyb::gil_scoped_release release;
      run = std::make_unique<sim::SlungLoadRun>(sim::runSlungLoadSimulation(cfg, c));
      json = sim::loopSummaryJson(run->loop);
    }
    out.append(pyb::make_tuple(json, wantLog ? pyb::object(loopLog(run->loop)) : pyb::none()));
  }
  return out;
}

}  // namespace

void bindSimRobots(pyb::module_& m) {
  m.def("_pendulum", &simPendulum, pyb::arg("config_text"), pyb::arg("config_name"),
        pyb::arg("plant"), pyb::arg("seed"), pyb::arg("start_angle"), pyb::arg("log"));
  m.def("_slung_load", &simSlungLoad, pyb::arg("controllers"), pyb::arg("config_text"),
        pyb::arg("config_name"), pyb::arg("plant"), pyb::arg("seed"), pyb::arg("trajectory"),
        pyb::arg("log"));
  m.def("slung_load_controllers", &sim::slungLoadControllers,
        "The controllers of sim.slung_load (load-aware MPC and load-unaware baseline).");
}

}  // namespace ommpc::py
