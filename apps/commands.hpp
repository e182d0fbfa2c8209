#pragma once
// The verbs of the `ommpc` command line; each returns the process exit code.
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}  // namespace CLI

namespace ommpc::app {

struct CheckOptions {
  int samples = 1000;
  unsigned long long seed = 1;
};
void addCheckCommand(CLI::App& app, CheckOptions& opt);
int runCheck(const CheckOptions& opt);

struct BenchOptions {
  bool json = false;
  int qps = 2000;
  int steps = 10000;
};
void addBenchCommand(CLI::App& app, BenchOptions& opt);
int runBench(const BenchOptions& opt);

struct SimQuadrotorOptions {
  std::vector<std::string> trajectories;
  std::string waypoints, config, plant, out;
  std::string seed;  ///< empty: the configuration's
  bool plot = false, json = false, quiet = false;
  std::string scenario;  ///< "recovery": the recovery study instead of trajectories
  int trials = 1000;
  int figureTrial = 0;                   ///< recovery: the trial whose flights are logged and drawn
  std::vector<std::string> controllers;  ///< recovery: empty means every one
  bool replay = false;                   ///< write replay.html (3-D replay) into the output dir
};
void addSimQuadrotorCommand(CLI::App& sim, SimQuadrotorOptions& opt);
int runSimQuadrotor(const SimQuadrotorOptions& opt);

struct SimUgvOptions {
  std::string surface, path, config, plant, out;
  std::optional<double> speed;  ///< absent: the configuration's
  std::string seed;
  bool plot = false, json = false, quiet = false;
  bool replay = false;  ///< write replay.html (3-D replay) into the output dir
};
void addSimUgvCommand(CLI::App& sim, SimUgvOptions& opt);
int runSimUgv(const SimUgvOptions& opt);

struct SimPendulumOptions {
  std::string config, plant, out, seed;
  std::optional<double> startAngle;  ///< deg; absent: the configuration's
  bool plot = false, json = false, quiet = false, keys = false;
};
void addSimPendulumCommand(CLI::App& sim, SimPendulumOptions& opt);
int runSimPendulum(const SimPendulumOptions& opt);

struct SimSlungLoadOptions {
  std::string trajectory, config, plant, out, seed;
  std::vector<std::string> controllers;  ///< empty: both
  bool plot = false, json = false, quiet = false, keys = false;
};
void addSimSlungLoadCommand(CLI::App& sim, SimSlungLoadOptions& opt);
int runSimSlungLoad(const SimSlungLoadOptions& opt);

struct CompareOptions {
  std::vector<std::string> trajectories, controllers;
  std::string config, plant, out;
  std::string seed;
  std::vector<double> timeScales;  ///< the actuator-limit study: each trajectory at each scale
  bool json = false, noFigures = false, quiet = false;
  bool replay = false;  ///< write replay.html (every controller in one 3-D scene) into the report
};
void addCompareCommand(CLI::App& app, CompareOptions& opt);
int runCompare(const CompareOptions& opt);

// `ommpc tune` and `ommpc ablation`: studies over trajectories and seeds (apps/study.cpp).
struct StudyOptions {
  std::vector<std::string> trajectories, controllers;
  std::string config, plant, out;
  std::vector<std::string> seeds;  ///< empty: the command's default
  int sweeps = 3;
  bool json = false, quiet = false;
};
void addTuneCommand(CLI::App& app, StudyOptions& opt);
int runTune(const StudyOptions& opt);
void addAblationCommand(CLI::App& app, StudyOptions& opt);
int runAblation(const StudyOptions& opt);
void addSeedsCommand(CLI::App& app, StudyOptions& opt);
struct IdentifyOptions {
  std::string log;
  double maxDelay = 0.05;
};
void addIdentifyCommand(CLI::App& app, IdentifyOptions& opt);
int runIdentify(const IdentifyOptions& opt);
int runSeeds(const StudyOptions& opt);

}  // namespace ommpc::app
