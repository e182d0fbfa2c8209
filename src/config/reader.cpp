#include "ommpc/config/reader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <new>
#include <sstream>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>

#include "../util/input.hpp"
#include "../util/text.hpp"
#include "ommpc/errors.hpp"

namespace ommpc::config {

namespace detail {
struct ReaderState {
  std::string source;
  std::string path;                    // "plant.motor"; empty at the top level
  YAML::Node node;                     // a mapping, or undefined/null for an absent section
  int line = 0;                        // 1-based line of the section's value, 0 when unknown
  std::vector<std::string> requested;  // keys asked for, in order
  std::vector<std::shared_ptr<ReaderState>> children;  // sections handed out by child()
  std::shared_ptr<const std::string> text;             // the document (for flow sequences)
};
}  // namespace detail

using Impl = detail::ReaderState;

namespace {

// A non-negative 64-bit integer: an optional '+', then digits only (std::from_chars).
bool parseUnsigned64(std::string_view s, std::uint64_t& x) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const char* last = s.data() + s.size();
  const auto r = std::from_chars(s.data(), last, x);
  return !s.empty() && r.ec == std::errc() && r.ptr == last;
}

int lineOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.is_null() ? 0 : m.line + 1;
}

std::string location(const std::string& source, int line) {
  // Appended piece by piece (GCC 12 warns falsely, -Wrestrict, on "literal" + std::string&&).
  std::string s = source.empty() ? std::string("<config>") : source;
  if (line > 0) {
    s.push_back(':');
    s.append(std::to_string(line));
  }
  s.append(": ");
  return s;
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing (null)";
  if (n.IsSequence()) return "a sequence of " + std::to_string(n.size());
  if (n.IsMap()) return "a mapping";
  return ommpc::detail::quote(n.Scalar(), 40, '"');
}

std::string formatBound(double v) {
  return Writer::formatDouble(v);
}

/// Shortest text for a number in messages: integers without ".0".
std::string formatPlain(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15) {
    return std::to_string(static_cast<long long>(v));
  }
  return formatBound(v);
}

// Locale-independent strict parsing of a whole scalar.
bool parseDouble(const std::string& text, double& out) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  if (first == last) return false;
  // YAML spellings of the special values, so they are recognized as numbers (and rejected as
  // non-finite with a precise message).
  static const char* const kInf[] = {".inf", ".Inf", ".INF"};
  const std::string body(first, last);
  const bool negative = !body.empty() && body[0] == '-';
  const std::string mag = negative ? body.substr(1) : body;
  for (const char* s : kInf) {
    if (mag == s) {
      out = negative ? -std::numeric_limits<double>::infinity()
                     : std::numeric_limits<double>::infinity();
      return true;
    }
  }
  if (body == ".nan" || body == ".NaN" || body == ".NAN") {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const auto r = std::from_chars(first, last, out);
  return r.ec == std::errc() && r.ptr == last;
}

bool parseInteger(const std::string& text, long long& out) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  if (first == last) return false;
  const auto r = std::from_chars(first, last, out);
  return r.ec == std::errc() && r.ptr == last;
}

/// One linear pass over the document: every mapping's keys are scalars and unique (a hash set
/// per mapping), and there are at most limits.maxNodes nodes (an alias counted at each use, so
/// that a "billion laughs" document stops early).
class DocumentCheck {
 public:
  DocumentCheck(const std::string& source, const ReaderLimits& limits)
      : source_(source), limits_(limits) {}
  void run(const YAML::Node& root) { visit(root); }

 private:
  std::string pathText() const {
    std::string p;
    for (const std::string& seg : path_) {
      if (!p.empty() && seg.front() != '[') p += '.';
      p += seg;
    }
    return p;
  }
  void count(const YAML::Node& n) {
    if (++nodes_ > limits_.maxNodes) {
      throw ConfigError(location(source_, lineOf(n)) + "the document has more than " +
                        std::to_string(limits_.maxNodes) +
                        " nodes (keys, values and entries, aliases counted at each use), the "
                        "limit ReaderLimits::maxNodes");
    }
  }
  void visit(const YAML::Node& n) {
    count(n);
    // An alias inside its own anchor (`a: &x [*x]`) is a cycle: without a bound the walk
    // recurses until the stack overflows. No configuration nests anywhere near this deep.
    constexpr std::size_t kMaxDepth = 64;
    if (path_.size() > kMaxDepth) {
      throw ConfigError(location(source_, lineOf(n)) + "the document nests deeper than " +
                        std::to_string(kMaxDepth) + " levels at " +
                        ommpc::detail::quote(pathText().substr(0, 60), 60) +
                        " (an alias used inside its own anchor?)");
    }
    if (n.IsSequence()) {
      std::size_t i = 0;
      for (auto it = n.begin(); it != n.end(); ++it, ++i) {
        std::string seg = "[";  // appended piece by piece (GCC 12 -Wrestrict, as above)
        seg.append(std::to_string(i));
        seg.push_back(']');
        path_.push_back(std::move(seg));
        visit(*it);
        path_.pop_back();
      }
    } else if (n.IsMap()) {
      std::unordered_map<std::string, int> seen;
      for (auto it = n.begin(); it != n.end(); ++it) {
        const int line = lineOf(it->first);
        if (!it->first.IsScalar()) {
          const std::string p = pathText();
          throw ConfigError(location(source_, line) + (p.empty() ? "" : p + ": ") +
                            "keys must be scalars");
        }
        count(it->first);
        const std::string& key = it->first.Scalar();
        const auto [at, inserted] = seen.emplace(key, line);
        if (!inserted) {
          throw ConfigError(location(source_, line) + "duplicate key " +
                            ommpc::detail::quote(join(pathText(), key), 120) + " (first at line " +
                            std::to_string(at->second) + ")");
        }
        path_.push_back(key);
        visit(it->second);
        path_.pop_back();
      }
    }
  }

  const std::string& source_;
  const ReaderLimits& limits_;
  long long nodes_ = 0;
  std::vector<std::string> path_;
};

/// The line of the start of a second document in `text` (0: none): a "---" line after content,
/// or content after a "..." line. Markers are recognised at the start of a line only, where no
/// scalar can begin with them (YAML 1.2, c-forbidden), so the scan needs no parse.
int secondDocumentLine(const std::string& text) {
  bool content = false, ended = false;
  int line = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view l(text.data() + pos, end - pos);
    pos = end + 1;
    ++line;
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    auto marker = [&](std::string_view m) {
      return l.substr(0, 3) == m && (l.size() == 3 || l[3] == ' ' || l[3] == '\t');
    };
    if (marker("---")) {
      if (content || ended) return line;
      content = true;  // the first document starts here (its content may follow on this line)
      continue;
    }
    if (marker("...")) {
      ended = true;
      continue;
    }
    const std::size_t first = l.find_first_not_of(" \t");
    if (first == std::string_view::npos || l[first] == '#') continue;
    if (l.front() == '%' && !content) continue;  // a directive
    if (ended) return line;
    content = true;
  }
  return 0;
}

/// Whether the flow sequence starting at `pos` in `text` ('[') has an empty entry that YAML
/// drops: a comma right before the closing ']' (comments, quotes and nesting skipped).
bool hasTrailingComma(const std::string& text, std::size_t pos) {
  if (pos >= text.size() || text[pos] != '[') return false;
  int depth = 0;
  char last = 0;  // the last significant character
  for (std::size_t i = pos; i < text.size(); ++i) {
    const char c = text[i];
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') continue;
    if (c == '#' && i > 0 && (text[i - 1] == ' ' || text[i - 1] == '\t' || text[i - 1] == '\n')) {
      while (i < text.size() && text[i] != '\n') ++i;
      continue;
    }
    if (c == '\'' || c == '"') {
      for (++i; i < text.size(); ++i) {
        if (c == '"' && text[i] == '\\') {
          ++i;
        } else if (text[i] == c) {
          if (c == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
            ++i;
          } else {
            break;
          }
        }
      }
      last = 'q';
      continue;
    }
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') {
      if (depth == 1 && c == ']' && last == ',') return true;
      if (--depth == 0) return false;
    }
    last = c;
  }
  return false;
}

}  // namespace

Reader::Reader() : impl_(std::make_shared<Impl>()) {}
Reader::~Reader() = default;
Reader::Reader(const Reader&) = default;
Reader& Reader::operator=(const Reader&) = default;
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;
Reader::Reader(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

Reader Reader::loadString(const std::string& text, const std::string& name,
                          const ReaderLimits& limits) {
  auto impl = std::make_shared<Impl>();
  impl->source = name;
  if (text.size() > limits.maxBytes) {
    throw ConfigError(location(name, 0) + std::to_string(text.size()) +
                      " bytes, more than the limit of " + std::to_string(limits.maxBytes) +
                      " (ReaderLimits::maxBytes)");
  }
  try {
    // Not YAML::LoadAll: yaml-cpp 0.7 can loop forever, allocating, looking for a second
    // document in malformed text (fuzz/regressions/quadrotor_yaml/); the markers are found
    // by a scan instead.
    if (const int second = secondDocumentLine(text); second > 0) {
      throw ConfigError(location(name, second) +
                        "a second YAML document (after '---' or '...'); a configuration file "
                        "holds one (remove the marker or split the file)");
    }
    impl->node = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    throw ConfigError(location(name, line) + "YAML syntax error: " + e.msg);
  } catch (const std::bad_alloc&) {
    throw ConfigError(location(name, 0) + "out of memory parsing the document (see ReaderLimits)");
  }
  if (impl->node.IsDefined() && !impl->node.IsNull() && !impl->node.IsMap()) {
    throw ConfigError(location(name, lineOf(impl->node)) +
                      "expected a mapping (key: value lines) at the top level, got " +
                      describe(impl->node));
  }
  impl->line = 1;
  DocumentCheck(name, limits).run(impl->node);
  impl->text = std::make_shared<const std::string>(text);
  return Reader(std::move(impl));
}

Reader Reader::loadFile(const std::string& path, const ReaderLimits& limits) {
  // Appended piece by piece (GCC 12 warns falsely, -Wrestrict, on "literal" + std::string&&).
  std::string where = "configuration file '";
  where.append(path);
  where.push_back('\'');
  std::string text;
  try {
    text = ommpc::detail::readInputFile(path, where, limits.maxBytes, "ReaderLimits::maxBytes",
                                        [&](const std::string& why) {
                                          std::string m = "cannot read configuration file '";
                                          m.append(path);
                                          m.append("': ");
                                          m.append(why);
                                          return m;
                                        });
  } catch (const std::bad_alloc&) {
    throw ConfigError(where + ": out of memory reading it");
  }
  return loadString(text, path, limits);
}

namespace {

// The value node of `key` in `impl`'s mapping (undefined when absent); records the request.
YAML::Node lookup(Impl& impl, const std::string& key) {
  if (std::find(impl.requested.begin(), impl.requested.end(), key) == impl.requested.end()) {
    impl.requested.push_back(key);
  }
  if (!impl.node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& map = impl.node;
  return map[key];
}

}  // namespace

bool Reader::has(const std::string& key) const {
  if (std::find(impl_->requested.begin(), impl_->requested.end(), key) == impl_->requested.end()) {
    impl_->requested.push_back(key);
  }
  if (!impl_->node.IsMap()) return false;
  const YAML::Node& map = impl_->node;
  return map[key].IsDefined();
}

bool Reader::isScalar(const std::string& key) const {
  if (!has(key)) return false;
  const YAML::Node& map = impl_->node;
  return map[key].IsScalar();
}

std::vector<std::string> Reader::keys() const {
  std::vector<std::string> out;
  if (!impl_->node.IsMap()) return out;
  for (auto it = impl_->node.begin(); it != impl_->node.end(); ++it) {
    out.push_back(it->first.Scalar());
  }
  return out;
}

bool Reader::empty() const {
  return !impl_->node.IsMap() || impl_->node.size() == 0;
}
const std::string& Reader::source() const {
  return impl_->source;
}
const std::string& Reader::path() const {
  return impl_->path;
}

void Reader::fail(const std::string& key, const std::string& message) const {
  int line = impl_->line;
  if (!key.empty() && impl_->node.IsMap()) {
    const YAML::Node& map = impl_->node;
    const YAML::Node v = map[key];
    if (v.IsDefined()) line = lineOf(v);
  }
  const std::string what = key.empty() ? impl_->path : join(impl_->path, key);
  throw ConfigError(location(impl_->source, line) + (what.empty() ? "" : what + ": ") + message);
}

Reader Reader::child(const std::string& key) const {
  const YAML::Node v = lookup(*impl_, key);
  for (const auto& existing : impl_->children) {
    if (existing->path == join(impl_->path, key)) return Reader(existing);  // same state
  }
  auto c = std::make_shared<Impl>();
  c->source = impl_->source;
  c->path = join(impl_->path, key);
  c->line = impl_->line;
  c->text = impl_->text;
  if (v.IsDefined()) {
    c->line = lineOf(v);
    if (!v.IsNull() && !v.IsMap()) {
      throw ConfigError(location(impl_->source, lineOf(v)) + c->path +
                        ": expected a section (a mapping of key: value), got " + describe(v));
    }
    if (v.IsMap()) c->node = v;
  }
  impl_->children.push_back(c);
  return Reader(std::move(c));
}

namespace {

[[noreturn]] void typeError(const Impl& impl, const std::string& key, const YAML::Node& v,
                            const std::string& expected) {
  throw ConfigError(location(impl.source, lineOf(v)) + join(impl.path, key) + ": expected " +
                    expected + ", got " + describe(v));
}

double numberOf(const Impl& impl, const std::string& key, const YAML::Node& v, double lo,
                double hi) {
  double x = 0.0;
  if (!v.IsScalar() || !parseDouble(v.Scalar(), x)) typeError(impl, key, v, "a number");
  if (!std::isfinite(x)) typeError(impl, key, v, "a finite number");
  if (!(x >= lo && x <= hi)) {
    throw ConfigError(location(impl.source, lineOf(v)) + join(impl.path, key) + " = " +
                      ommpc::detail::quote(v.Scalar(), 40, 0) + " is out of range [" +
                      formatPlain(lo) + ", " + formatPlain(hi) + "]");
  }
  return x;
}

}  // namespace

bool Reader::get(const std::string& key, double& value, double lo, double hi) const {
  const YAML::Node v = lookup(*impl_, key);
  if (!v.IsDefined()) return false;
  value = numberOf(*impl_, key, v, lo, hi);
  return true;
}

bool Reader::get(const std::string& key, int& value, int lo, int hi) const {
  const YAML::Node v = lookup(*impl_, key);
  if (!v.IsDefined()) return false;
  long long x = 0;
  if (!v.IsScalar() || !parseInteger(v.Scalar(), x)) typeError(*impl_, key, v, "an integer");
  if (x < lo || x > hi) {
    throw ConfigError(location(impl_->source, lineOf(v)) + join(impl_->path, key) + " = " +
                      ommpc::detail::quote(v.Scalar(), 40, 0) + " is out of range [" +
                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  value = static_cast<int>(x);
  return true;
}

bool Reader::get(const std::string& key, std::uint64_t& value) const {
  const YAML::Node v = lookup(*impl_, key);
  if (!v.IsDefined()) return false;
  std::uint64_t x = 0;
  const bool ok = v.IsScalar() && parseUnsigned64(v.Scalar(), x);
  if (!ok) typeError(*impl_, key, v, "a non-negative integer (64 bit)");
  value = x;
  return true;
}

bool Reader::get(const std::string& key, bool& value) const {
  const YAML::Node v = lookup(*impl_, key);
  if (!v.IsDefined()) return false;
  static const char* const kTrue[] = {"true", "True", "TRUE", "yes", "Yes",
                                      "YES",  "on",   "On",   "ON"};
  static const char* const kFalse[] = {"false", "False", "FALSE", "no", "No",
                                       "NO",    "off",   "Off",   "OFF"};
  if (v.IsScalar()) {
    for (const char* s : kTrue) {
      if (v.Scalar() == s) {
        value = true;
        return true;
      }
    }
    for (const char* s : kFalse) {
      if (v.Scalar() == s) {
        value = false;
        return true;
      }
    }
  }
  typeError(*impl_, key, v, "true or false");
}

bool Reader::get(const std::string& key, std::string& value,
                 const std::vector<std::string>& allowed) const {
  const YAML::Node v = lookup(*impl_, key);
  if (!v.IsDefined()) return false;
  if (!v.IsScalar()) typeError(*impl_, key, v, "a string");
  const std::string& s = v.Scalar();
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw ConfigError(location(impl_->source, lineOf(v)) + join(impl_->path, key) + ": " +
                      ommpc::detail::quote(s) + " is not one of: " + list);
  }
  value = s;
  return true;
}

bool Reader::get(const std::string& key, Eigen::Vector3d& value, double lo, double hi) const {
  Eigen::VectorXd tmp;
  if (!getVector(key, tmp, 3, lo, hi)) return false;
  value = tmp;
  return true;
}

bool Reader::getVector(const std::string& key, Eigen::VectorXd& value, int size, double lo,
                       double hi) const {
  const YAML::Node v = lookup(*impl_, key);
  if (!v.IsDefined()) return false;
  const std::string want =
      size >= 0 ? "a sequence of " + std::to_string(size) + " numbers" : "a sequence of numbers";
  if (!v.IsSequence()) typeError(*impl_, key, v, want);
  const int n = static_cast<int>(v.size());
  if (impl_->text && hasTrailingComma(*impl_->text, static_cast<std::size_t>(v.Mark().pos))) {
    throw ConfigError(location(impl_->source, lineOf(v)) + join(impl_->path, key) +
                      ": empty entry (a comma before ']'); remove the trailing comma");
  }
  if ((size >= 0 && n != size) || n == 0) typeError(*impl_, key, v, want);
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) {
    out[i] = numberOf(*impl_, key + "[" + std::to_string(i) + "]", v[i], lo, hi);
  }
  value = out;
  return true;
}

namespace {

/// The path of a section below `impl` that knows `key` (breadth first), empty if none.
std::string sectionOf(const Impl& impl, const std::string& key) {
  std::vector<const Impl*> queue;
  for (const auto& c : impl.children) queue.push_back(c.get());
  for (std::size_t i = 0; i < queue.size(); ++i) {
    const Impl& s = *queue[i];
    if (std::find(s.requested.begin(), s.requested.end(), key) != s.requested.end()) return s.path;
    for (const auto& c : s.children) queue.push_back(c.get());
  }
  return {};
}

}  // namespace

void Reader::finish() const {
  const Impl& impl = *impl_;
  if (impl.node.IsMap()) {
    for (auto it = impl.node.begin(); it != impl.node.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (std::find(impl.requested.begin(), impl.requested.end(), key) != impl.requested.end()) {
        continue;
      }
      std::string msg = location(impl.source, lineOf(it->first)) + "unknown key " +
                        ommpc::detail::quote(join(impl.path, key), 120);
      if (impl.requested.empty()) {
        msg += " (this section takes no keys)";
      } else {
        msg += " (known: ";
        for (std::size_t i = 0; i < impl.requested.size(); ++i)
          msg += (i ? ", " : "") + impl.requested[i];
        // Close matches only (ommpc::detail::closestName: one edit in keys of up to 4
        // characters, two in longer ones, ignoring case).
        const std::string best = ommpc::detail::closestName(key, impl.requested);
        if (!best.empty()) {
          msg += "; did you mean '" + best + "'?";
        } else if (const std::string home = sectionOf(impl, key); !home.empty()) {
          msg += "; '" + key + "' belongs in section '" + home + "'";
        }
        msg += ")";
      }
      throw ConfigError(msg);
    }
  }
  for (const auto& c : impl.children) Reader(c).finish();
}

std::uint64_t parseSeed(std::string_view text, const std::string& where) {
  std::uint64_t v = 0;
  if (!parseUnsigned64(text, v))
    throw ConfigError(where + ": expected a seed in [0, 18446744073709551615], got " +
                      ommpc::detail::quote(text));
  return v;
}

}  // namespace ommpc::config
