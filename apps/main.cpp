// `ommpc`: the command line of ommpc. Parses (apps/cli.cpp), runs the chosen verb, and maps
// every failure to a message and a documented exit code (apps/output.hpp, docs/cli.md).
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "ommpc/errors.hpp"
#include "output.hpp"

namespace ommpc::app {
namespace {

// A usage error: "ommpc: error: ..." and where to look, exit code 2.
int usageError(const UsageError& e) {
  std::cerr << "ommpc: error: " << e.message << "\n"
            << "Run '" << e.command << " --help' for usage.\n";
  return kExitUsage;
}

// A command named without the subcommand it needs (`ommpc`, `ommpc sim`): its usage on stderr.
int missingSubcommand(const CLI::App& app) {
  std::cerr << helpOf(app);
  return kExitUsage;
}

// The command that ran ("ommpc sim quadrotor"): the one whose --help a usage error suggests.
std::string commandPath(const CLI::App& app) {
  std::string path = app.get_name();
  for (const CLI::App* a = &app;;) {
    const std::vector<CLI::App*> subs = a->get_subcommands();
    if (subs.empty()) return path;
    a = subs.front();
    path += " " + a->get_name();
  }
}

int dispatch(const Cli& c) {
  if (c.app.got_subcommand("check")) return runCheck(c.check);
  if (c.app.got_subcommand("bench")) return runBench(c.bench);
  if (c.app.got_subcommand("sim")) {
    if (c.sim->got_subcommand("quadrotor")) return runSimQuadrotor(c.simQuad);
    if (c.sim->got_subcommand("ugv")) return runSimUgv(c.simUgv);
    if (c.sim->got_subcommand("pendulum")) return runSimPendulum(c.simPendulum);
    if (c.sim->got_subcommand("slung-load")) return runSimSlungLoad(c.simSlungLoad);
    return missingSubcommand(*c.sim);
  }
  if (c.app.got_subcommand("compare")) return runCompare(c.compare);
  if (c.app.got_subcommand("tune")) return runTune(c.tune);
  if (c.app.got_subcommand("ablation")) return runAblation(c.ablation);
  if (c.app.got_subcommand("study")) return runSeeds(c.study);
  if (c.app.got_subcommand("identify")) return runIdentify(c.identify);
  if (c.app.got_subcommand("help")) {
    std::string text;
    UsageError error;
    if (!commandHelp(c, c.helpTopic, text, error)) return usageError(error);
    std::cout << text;
    return kExitOk;
  }
  if (c.app.got_subcommand("completion")) {
    std::cout << completionScript(c, c.completionShell);
    return kExitOk;
  }
  return missingSubcommand(c.app);
}

}  // namespace
}  // namespace ommpc::app

int main(int argc, char** argv) {
  using namespace ommpc::app;
  const std::unique_ptr<Cli> cli = makeCli(versionLine());
  try {
    cli->app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
      cli->app.exit(e);  // --help, --version
      return kExitOk;
    }
    return usageError(explainUsageError(*cli, std::vector<std::string>(argv + 1, argv + argc), e));
  }
  try {
    return dispatch(*cli);
  } catch (const CommandLineError& e) {
    return usageError({e.what(), commandPath(cli->app)});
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
