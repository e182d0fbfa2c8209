#pragma once
// What the verbs of the command line share about their results: the exit codes, the output
// directory (files complete or absent), the JSON they print, and the figure scripts.
#include <sstream>
#include <string>
#include <vector>

#include "ommpc/errors.hpp"
#include "ommpc/io/files.hpp"

namespace ommpc::app {

/// A usage error found after parsing: the options given together do not make sense (`-t`
/// missing, `--trials` without `--scenario recovery`, ...). apps/main.cpp prints it with the
/// command's --help hint and exits kExitUsage (2), as for a parse error.
struct CommandLineError : ConfigError {
  using ConfigError::ConfigError;
};

/// The exit codes of `ommpc` (docs/cli.md).
inline constexpr int kExitOk = 0;        ///< success
inline constexpr int kExitError = 1;     ///< bad input (file, configuration, value) or failure
inline constexpr int kExitUsage = 2;     ///< the command line itself is malformed
inline constexpr int kExitDiverged = 3;  ///< the runs finished, one or more diverged / stopped
inline constexpr int kExitIo = 4;        ///< an output could not be written (disk, permissions)

/// The output directory of a run. Creating it removes the stale results of an earlier run
/// (`stale`: summary.json, config.yaml, report.md, ...) so that a run that fails half-way never
/// leaves a complete-looking summary beside its new logs; every file is then written atomically
/// (io::writeFileAtomic) and logs get distinct names (io::UniqueStems).
class OutputDir {
 public:
  OutputDir() = default;  ///< no output
  OutputDir(std::string dir, const std::vector<std::string>& stale);
  bool enabled() const { return !dir_.empty(); }
  const std::string& dir() const { return dir_; }
  /// dir/name
  std::string path(const std::string& name) const;
  /// A distinct file name "<safe stem><suffix>" for data named `name`.
  std::string uniqueName(const std::string& name, const std::string& suffix);
  /// Writes dir/name atomically; returns the path.
  std::string write(const std::string& name, const std::string& text) const;

 private:
  std::string dir_;
  io::UniqueStems stems_;
};

/// The record of a finished run in `out` (nothing when it is disabled): config.yaml (the resolved
/// configuration, `cfg.write(std::ostream&)`), then summary.json last — its presence says the
/// run is complete.
template <class Config>
void writeRunRecord(const OutputDir& out, const Config& cfg, const std::string& summaryJson) {
  if (!out.enabled()) return;
  std::ostringstream c;
  cfg.write(c);
  out.write("config.yaml", c.str());
  out.write("summary.json", summaryJson);
}

/// CommandLineError "<option>: '<name>' given twice" when a name of `names` repeats.
void requireDistinct(const std::vector<std::string>& names, const std::string& option);

/// A JSON array of JSON object texts, each given one extra field `key` = `value` when `key` is
/// not empty; pretty-printed.
std::string jsonArray(const std::vector<std::string>& objects);
/// One JSON value text, pretty-printed, with a final newline.
std::string jsonPretty(const std::string& value);
/// One JSON object text with the field `key` = `value` appended.
std::string jsonWith(const std::string& object, const std::string& key, const std::string& value);

/// Writes the figure script `scriptName` (its text `script`) into `out` and runs it with
/// /usr/bin/python3 in isolated mode on `args` (made absolute; no shell). ommpc::Error naming
/// `what` when it fails.
void runPlotScript(const OutputDir& out, const std::string& scriptName, const char* script,
                   const std::vector<std::string>& args, const std::string& what);

/// A column of a summary table on the terminal (formatTable).
struct TableColumn {
  std::string header;  ///< printed at the top: the JSON key, or a short name for it
  std::string key;     ///< the JSON key of the summary it shows, when the header is short
  std::string unit;    ///< "m", "deg", ... or ""
  bool narrow = true;  ///< in the default table; false: --wide only
  bool left = false;   ///< text: left-aligned (numbers are right-aligned)
  /// text (left) only: a longer cell is cut to this many columns, ending in "~"; 0: never
  std::size_t maxWidth = 24;
};
/// `text` with every control byte (< 0x20, 0x7f: ESC, newline, ...) replaced by '?', for the
/// terminal: a name from a file cannot recolour it or split a line.
std::string terminalSafe(std::string text);
/// A table for the terminal: the header, the rows (cells already formatted, one per column;
/// made terminalSafe, text cut to its column's maxWidth with a trailing "~") and,
/// under it, a legend (headed `legendTitle`) naming each short header's JSON key (or, for a verb
/// without JSON, what the column shows) and unit. Only the narrow columns unless `wide`; each
/// column as wide as its longest cell. The narrow tables of the verbs fit 100 columns
/// (tests/cli/conventions.sh).
std::string formatTable(const std::vector<TableColumn>& columns,
                        const std::vector<std::vector<std::string>>& rows, bool wide,
                        const std::string& legendTitle = "JSON keys:");
/// A number for a table cell: printf's %.<decimals>f (or %.<decimals>e when `scientific`).
std::string cellf(double value, int decimals, bool scientific = false);

}  // namespace ommpc::app
