#pragma once
/// \file input.hpp
/// Internal helpers shared by the file readers (trajectory, waypoint and path CSV, grid CSV and
/// PGM, PLY and XYZ, YAML): checked opening of input files, line splitting that accepts every
/// line end, and quoting of offending text in messages. Not installed, not public API.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace ommpc::detail {

/// `text` for an error message: at most `maxChars` bytes of it (then "…" and the total length),
/// with quotes, backslashes and non-printable bytes escaped (\n, \r, \t, \xNN), between single
/// quotes (`mark`; '"' for double quotes, 0 for none). Linear in min(text.size(), maxChars).
std::string quote(std::string_view text, std::size_t maxChars = 40, char mark = '\'');

/// Reads the whole file `path`, after checking (std::filesystem::status) that it is a regular
/// file — not a directory, FIFO, socket or device, which would block or misbehave — and that
/// it is no larger than `maxBytes`. Errors are ConfigError "<where>: <reason>"; the size error
/// names `limitName` (e.g. "CsvLimits::maxBytes") as the setting to raise; a file that does not
/// exist or cannot be opened gives `cannotOpen(reason)` (each reader keeps its wording).
std::string readInputFile(const std::string& path, const std::string& where,
                          std::uintmax_t maxBytes, const char* limitName,
                          const std::function<std::string(const std::string&)>& cannotOpen);

/// Lines of a text: '\n', "\r\n" and a lone '\r' all end a line; a UTF-8 byte order mark at
/// the start is skipped. The lines do not include their end.
class LineSplitter {
 public:
  explicit LineSplitter(std::string_view text);
  /// The next line and its number (1-based); false at the end of the text.
  bool next(std::string_view& line);
  int lineNumber() const { return line_; }
  /// The text after the current line (for formats with a binary body).
  std::size_t position() const { return pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 0;
};

/// True when `text` starts with a UTF-8 byte order mark (EF BB BF).
inline bool hasBom(std::string_view text) {
  return text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF";
}

}  // namespace ommpc::detail
