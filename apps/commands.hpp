#pragma once
// The verbs of the `ommpc` command line; each returns the process exit code.
#include <CLI/CLI.hpp>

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

}  // namespace ommpc::app
