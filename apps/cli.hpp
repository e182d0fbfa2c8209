#pragma once
// The command line's parser: every verb's options (apps/cli.cpp), apart from running them, so
// that the parser can be tested and fuzzed on its own (fuzz/fuzz_cli.cpp).
#include <CLI/CLI.hpp>
#include <memory>

#include "commands.hpp"

namespace ommpc::app {

struct Cli {
  CLI::App app{"ommpc — on-manifold model predictive control"};
  CLI::App* sim = nullptr;
  CheckOptions check;
  BenchOptions bench;
  SimQuadrotorOptions simQuad;
  SimUgvOptions simUgv;
  SimPendulumOptions simPendulum;
  SimSlungLoadOptions simSlungLoad;
  CompareOptions compare;
  StudyOptions tune, ablation, study;
  IdentifyOptions identify;
};

/// The parser of `ommpc` with every verb and option; parse with cli->app.parse(argc, argv).
std::unique_ptr<Cli> makeCli();

}  // namespace ommpc::app
