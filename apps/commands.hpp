#pragma once
// The verbs of the `ommpc` command line and their options (parsed in apps/cli.cpp); each verb
// returns the process exit code.
#include <optional>
#include <string>
#include <vector>

namespace ommpc::app {

struct CheckOptions {
  int samples = 1000;
  unsigned long long seed = 1;
};
int runCheck(const CheckOptions& opt);

struct BenchOptions {
  bool json = false;
  int qps = 2000;
  int steps = 10000;
};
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
  bool hdf5 = false;                     ///< also write each log as HDF5 (docs/logs.md)
  bool wide = false;  ///< --wide: every column of the table (default: fits 100 columns)
  bool keys = false;  ///< --keys: list the configuration keys and exit
};
int runSimQuadrotor(const SimQuadrotorOptions& opt);

struct SimUgvOptions {
  std::string surface, path, config, plant, out;
  std::optional<double> speed;  ///< absent: the configuration's
  std::string seed;
  bool plot = false, json = false, quiet = false;
  bool replay = false;  ///< write replay.html (3-D replay) into the output dir
  bool hdf5 = false;    ///< also write the log as HDF5 (docs/logs.md)
  bool wide = false;    ///< --wide: every column of the table (default: fits 100 columns)
  bool keys = false;    ///< --keys: list the configuration keys and exit
};
int runSimUgv(const SimUgvOptions& opt);

struct SimPendulumOptions {
  std::string config, plant, out, seed;
  std::optional<double> startAngle;  ///< deg; absent: the configuration's
  bool plot = false, json = false, quiet = false, keys = false;
  bool wide = false;  ///< --wide: every column of the table (default: fits 100 columns)
};
int runSimPendulum(const SimPendulumOptions& opt);

struct SimSlungLoadOptions {
  std::string trajectory, config, plant, out, seed;
  std::vector<std::string> controllers;  ///< empty: both
  bool plot = false, json = false, quiet = false, keys = false;
  bool wide = false;  ///< --wide: every column of the table (default: fits 100 columns)
};
int runSimSlungLoad(const SimSlungLoadOptions& opt);

struct CompareOptions {
  std::vector<std::string> trajectories, controllers;
  std::string config, plant, out;
  std::string seed;
  std::vector<double> timeScales;  ///< the actuator-limit study: each trajectory at each scale
  bool json = false, noFigures = false, quiet = false;
  bool replay = false;  ///< write replay.html (every controller in one 3-D scene) into the report
  bool hdf5 = false;    ///< also write each log as HDF5 (docs/logs.md)
  bool wide = false;    ///< --wide: every column of the table (default: fits 100 columns)
};
int runCompare(const CompareOptions& opt);

// `ommpc tune` and `ommpc ablation`: studies over trajectories and seeds (apps/study.cpp).
struct StudyOptions {
  std::vector<std::string> trajectories, controllers;
  std::string config, plant, out;
  std::vector<std::string> seeds;  ///< empty: the command's default
  int sweeps = 3;
  bool json = false, quiet = false;
  bool wide = false;  ///< --wide: every column of the table (default: fits 100 columns)
};
int runTune(const StudyOptions& opt);
int runAblation(const StudyOptions& opt);
struct IdentifyOptions {
  std::string log;
  double maxDelay = 0.05;
};
int runIdentify(const IdentifyOptions& opt);
int runSeeds(const StudyOptions& opt);

}  // namespace ommpc::app
