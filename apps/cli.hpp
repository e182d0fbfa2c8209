#pragma once
// The command line's parser: every verb's options (apps/cli.cpp), apart from running them, so
// that the parser can be tested and fuzzed on its own (fuzz/fuzz_cli.cpp). Also what the parser
// knows about itself: help (`ommpc help COMMAND`), the usage-error message with its "did you
// mean", and the shell completion scripts (docs/cli.md).
#include <CLI/CLI.hpp>
#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "ommpc/version.hpp"

namespace ommpc::app {

struct Cli {
  CLI::App app{"ommpc — on-manifold model predictive control", "ommpc"};
  CLI::App* sim = nullptr;
  CLI::App* help = nullptr;        ///< `ommpc help [COMMAND...]`
  CLI::App* completion = nullptr;  ///< `ommpc completion bash|zsh`
  std::vector<std::string> helpTopic;
  std::string completionShell;
  CheckOptions check;
  BenchOptions bench;
  SimQuadrotorOptions simQuad;
  SimUgvOptions simUgv;
  SimPendulumOptions simPendulum;
  SimSlungLoadOptions simSlungLoad;
  CompareOptions compare;
  StudyOptions tune, ablation, study;
  IdentifyOptions identify;
  /// The values the completion scripts offer after an option (names of trajectories, ...).
  std::map<const CLI::Option*, std::vector<std::string>> values;
};

/// The parser of `ommpc` with every verb and option; parse with cli->app.parse(argc, argv).
/// `version` is what -V/--version prints after "ommpc " (the app adds the commit, build type).
std::unique_ptr<Cli> makeCli(const std::string& version = kVersionString);

/// The width help text is wrapped to: $COLUMNS, else the terminal's (stdout, then stderr), else
/// 80; at least 40, at most 100.
std::size_t helpWidth();

/// A usage error explained: the message (with a "did you mean" for an unknown command or option
/// where one is close) and the command whose --help to suggest ("ommpc sim quadrotor").
struct UsageError {
  std::string message;
  std::string command;
};
/// Explains the parse error `e` of `args` (argv without the program name).
UsageError explainUsageError(const Cli& cli, const std::vector<std::string>& args,
                             const CLI::Error& e);

/// The help of the command named by `words` ({} the top level, {"sim", "quadrotor"}) in `text`;
/// false, with `error` filled (did you mean), when a word names no command.
bool commandHelp(const Cli& cli, const std::vector<std::string>& words, std::string& text,
                 UsageError& error);
/// The help of the command `app` itself (its usage, options, subcommands and footer).
std::string helpOf(const CLI::App& app);

/// A completion script for `shell` ("bash" or "zsh") generated from the parser's commands,
/// options and known values.
std::string completionScript(const Cli& cli, const std::string& shell);

}  // namespace ommpc::app
