// `ommpc`: the command line of ommpc.
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "ommpc/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"ommpc — on-manifold model predictive control"};
  app.set_version_flag("--version", ommpc::kVersionString);
  app.require_subcommand(1);
  ommpc::app::CheckOptions check;
  ommpc::app::addCheckCommand(app, check);
  ommpc::app::BenchOptions bench;
  ommpc::app::addBenchCommand(app, bench);
  CLI::App* sim = app.add_subcommand("sim", "closed-loop simulations (quadrotor, ugv)");
  sim->require_subcommand(1);
  ommpc::app::SimQuadrotorOptions simQuad;
  ommpc::app::addSimQuadrotorCommand(*sim, simQuad);
  ommpc::app::SimUgvOptions simUgv;
  ommpc::app::addSimUgvCommand(*sim, simUgv);
  ommpc::app::CompareOptions compare;
  ommpc::app::addCompareCommand(app, compare);
  CLI11_PARSE(app, argc, argv);
  try {
    if (app.got_subcommand("check")) return ommpc::app::runCheck(check);
    if (app.got_subcommand("bench")) return ommpc::app::runBench(bench);
    if (sim->got_subcommand("quadrotor")) return ommpc::app::runSimQuadrotor(simQuad);
    if (sim->got_subcommand("ugv")) return ommpc::app::runSimUgv(simUgv);
    if (app.got_subcommand("compare")) return ommpc::app::runCompare(compare);
  } catch (const std::exception& e) {
    std::cerr << "ommpc: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
