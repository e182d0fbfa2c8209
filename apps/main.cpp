// `ommpc`: the command line of ommpc. Parses (apps/cli.cpp), runs the chosen verb, and maps
// every failure to a message and a documented exit code (apps/output.hpp, docs/cli.md).
#include <exception>
#include <iostream>
#include <new>

#include "cli.hpp"
#include "ommpc/errors.hpp"
#include "output.hpp"

namespace ommpc::app {
namespace {

int dispatch(const Cli& c) {
  if (c.app.got_subcommand("check")) return runCheck(c.check);
  if (c.app.got_subcommand("bench")) return runBench(c.bench);
  if (c.sim->got_subcommand("quadrotor")) return runSimQuadrotor(c.simQuad);
  if (c.sim->got_subcommand("ugv")) return runSimUgv(c.simUgv);
  if (c.sim->got_subcommand("pendulum")) return runSimPendulum(c.simPendulum);
  if (c.sim->got_subcommand("slung-load")) return runSimSlungLoad(c.simSlungLoad);
  if (c.app.got_subcommand("compare")) return runCompare(c.compare);
  if (c.app.got_subcommand("tune")) return runTune(c.tune);
  if (c.app.got_subcommand("ablation")) return runAblation(c.ablation);
  if (c.app.got_subcommand("study")) return runSeeds(c.study);
  if (c.app.got_subcommand("identify")) return runIdentify(c.identify);
  return kExitUsage;
}

}  // namespace
}  // namespace ommpc::app

int main(int argc, char** argv) {
  using namespace ommpc::app;
  const std::unique_ptr<Cli> cli = makeCli();
  try {
    cli->app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = cli->app.exit(e);  // prints help/version, or the message
    return rc == 0 ? kExitOk : kExitUsage;
  }
  try {
    return dispatch(*cli);
  } catch (const ommpc::IoError& e) {
    std::cerr << "ommpc: error: " << e.what() << "\n";
    return kExitIo;
  } catch (const std::bad_alloc&) {
    std::cerr << "ommpc: error: out of memory\n";
    return kExitError;
  } catch (const std::exception& e) {
    std::cerr << "ommpc: error: " << e.what() << "\n";
    return kExitError;
  }
}
