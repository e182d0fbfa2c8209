#include "output.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "ommpc/errors.hpp"
#include "ommpc/io/process.hpp"

namespace ommpc::app {

OutputDir::OutputDir(std::string dir, const std::vector<std::string>& stale)
    : dir_(std::move(dir)) {
  io::ensureDirectory(dir_);
  for (const std::string& s : stale) io::removeStale(path(s));
}

std::string OutputDir::path(const std::string& name) const {
  return dir_ + "/" + name;
}

std::string OutputDir::uniqueName(const std::string& name, const std::string& suffix) {
  return stems_.take(io::safeFileStem(name)) + suffix;
}

std::string OutputDir::write(const std::string& name, const std::string& text) const {
  const std::string p = path(name);
  io::writeFileAtomic(p, text);
  return p;
}

std::string jsonArray(const std::vector<std::string>& objects) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const std::string& o : objects) a.push_back(nlohmann::ordered_json::parse(o));
  return a.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

std::string jsonPretty(const std::string& value) {
  return nlohmann::ordered_json::parse(value).dump(
             2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) +
         "\n";
}

std::string jsonWith(const std::string& object, const std::string& key, const std::string& value) {
  nlohmann::ordered_json o = nlohmann::ordered_json::parse(object);
  o[key] = value;
  return o.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

void runPlotScript(const OutputDir& out, const std::string& scriptName, const char* script,
                   const std::vector<std::string>& args, const std::string& what) {
  const std::string file = out.write(scriptName, script);
  // -I: isolated mode, so that nothing in the output directory or the environment is imported
  std::vector<std::string> argv{"/usr/bin/python3", "-I", std::filesystem::absolute(file).string()};
  for (const std::string& a : args) argv.push_back(std::filesystem::absolute(a).string());
  const int rc = io::runProcess(argv);
  if (rc != 0)
    throw Error("plotting failed for " + what + " (python3 exited with " + std::to_string(rc) +
                "; the figures need /usr/bin/python3 with python3-matplotlib: apt-get install "
                "python3-matplotlib)");
}

namespace {
// The columns `s` takes on a terminal: its UTF-8 code points (continuation bytes take none).
std::size_t displayWidth(const std::string& s) {
  return static_cast<std::size_t>(std::count_if(
      s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}
// `s` cut to `width` columns with a trailing '~' when longer (at a code point's start).
std::string truncated(const std::string& s, std::size_t width) {
  if (width == 0 || displayWidth(s) <= width) return s;
  std::size_t cols = 0, at = 0;
  for (; at < s.size(); ++at)
    if ((static_cast<unsigned char>(s[at]) & 0xC0) != 0x80 && ++cols == width) break;
  return s.substr(0, at) + "~";
}
}  // namespace

void requireDistinct(const std::vector<std::string>& names, const std::string& option) {
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (names[i] == names[j])
        throw CommandLineError(option + ": '" + terminalSafe(names[i]) + "' given twice");
}

std::string terminalSafe(std::string text) {
  for (char& c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return text;
}

std::string formatTable(const std::vector<TableColumn>& columns,
                        const std::vector<std::vector<std::string>>& rows, bool wide,
                        const std::string& legendTitle) {
  std::vector<std::size_t> shown;
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (wide || columns[c].narrow) shown.push_back(c);
  // every cell made safe for the terminal (no control byte, no escape sequence) and a long text
  // (a trajectory file's name) cut to its column's maxWidth; the JSON keeps the full text
  std::vector<std::vector<std::string>> safe;
  for (const auto& r : rows) {
    std::vector<std::string> cells;
    for (std::size_t c = 0; c < r.size(); ++c) {
      std::string cell = terminalSafe(r[c]);
      if (c < columns.size() && columns[c].left) cell = truncated(cell, columns[c].maxWidth);
      cells.push_back(std::move(cell));
    }
    safe.push_back(std::move(cells));
  }
  std::vector<std::size_t> width(columns.size(), 0);
  for (std::size_t c : shown) {
    width[c] = displayWidth(columns[c].header);
    for (const auto& r : safe)
      if (c < r.size()) width[c] = std::max(width[c], displayWidth(r[c]));
  }
  auto line = [&](auto&& cellOf) {
    std::string out;
    for (std::size_t i = 0; i < shown.size(); ++i) {
      const std::size_t c = shown[i];
      const std::string cell = cellOf(c);
      const std::string pad(width[c] - std::min(width[c], displayWidth(cell)), ' ');
      if (i > 0) out += ' ';
      out += columns[c].left ? cell + pad : pad + cell;
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out + "\n";
  };
  std::string out = line([&](std::size_t c) { return columns[c].header; });
  for (const auto& r : safe) out += line([&](std::size_t c) { return c < r.size() ? r[c] : ""; });
  // The legend: "pos_mean = pos_err_mean_m (m), ...", wrapped to 100 columns.
  std::vector<std::string> items;
  for (std::size_t c : shown) {
    const TableColumn& col = columns[c];
    if (col.header.empty() || (col.key.empty() && col.unit.empty())) continue;
    // a column named as its key (failed): the key without "= key"
    std::string item = col.header;
    if (!col.key.empty() && col.key != col.header) item += " = " + col.key;
    if (!col.unit.empty()) item += " (" + col.unit + ")";
    items.push_back(item);
  }
  if (!items.empty()) {
    std::string legend = legendTitle;
    std::size_t col = legend.size();
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string item = items[i] + (i + 1 < items.size() ? "," : "");
      if (col + 1 + item.size() > 100) {
        legend += "\n ";
        col = 1;
      }
      legend += " " + item;
      col += 1 + item.size();
    }
    out += legend + "\n";
  }
  return out;
}

std::string cellf(double value, int decimals, bool scientific) {
  char buf[64];
  if (scientific)
    std::snprintf(buf, sizeof buf, "%.*e", decimals, value);
  else
    std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

}  // namespace ommpc::app
