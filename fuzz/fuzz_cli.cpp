// libFuzzer target: the command line's parser (apps/cli.cpp) and the option checks that run
// before a verb starts. The input is split at NUL and newline bytes into at most 32 arguments
// after "ommpc". Expected outcomes: a parse (and `ommpc help`'s text), a CLI::ParseError (usage
// error, exit 2, explained by explainUsageError with its "did you mean"), or an ommpc::ConfigError
// from a value check; anything else (another exception, a crash, a sanitizer report, a hang) is a
// finding. No verb is run.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cli.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"ommpc"};
  std::string cur;
  for (std::size_t i = 0; i < size && args.size() < 33; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\0' || c == '\n') {
      args.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty() && args.size() < 33) args.push_back(cur);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  const auto cli = ommpc::app::makeCli();
  try {
    cli->app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    // help, version or a usage error: its explanation (did you mean) must not fail either
    (void)ommpc::app::explainUsageError(*cli,
                                        std::vector<std::string>(args.begin() + 1, args.end()), e);
    return 0;
  }
  if (cli->app.got_subcommand("help")) {  // `ommpc help WORDS...`
    std::string text;
    ommpc::app::UsageError error;
    (void)ommpc::app::commandHelp(*cli, cli->helpTopic, text, error);
  }
  try {
    for (const std::string* s : {&cli->simQuad.seed, &cli->simUgv.seed, &cli->compare.seed})
      if (!s->empty()) ommpc::config::parseSeed(*s, "--seed");
    for (const auto* o : {&cli->tune, &cli->ablation, &cli->study})
      for (const std::string& s : o->seeds) ommpc::config::parseSeed(s, "--seeds");
  } catch (const ommpc::ConfigError&) {
  }
  return 0;
}
