#pragma once
/// \file reader.hpp
/// Validating access to YAML configuration files, and a small YAML writer.
///
/// `config::Reader` wraps one mapping (a "section") of a YAML document. Getters leave the
/// caller's default in place when a key is absent and check type and range when it is present;
/// `finish()` reports keys that no getter asked for (typos). Every problem is an
/// ommpc::ConfigError whose message names the file, the line and the full key path:
///
///     quad.yaml:12: plant.motor.tau_up: expected a number, got "fast"
///     quad.yaml:7: unknown key 'plant.motr' (known: mass, inertia, motor; did you mean 'motor'?)
///     quad.yaml:9: plant.mass = -1 is out of range [0.05, 100]
///
/// Typical use:
///
///     config::Reader root = config::Reader::loadFile("sim.yaml");
///     config::Reader plant = root.child("plant");      // absent: empty, all defaults
///     plant.get("mass", params.mass, 0.05, 100.0);
///     plant.child("motor").get("tau_up", params.tauUp, 0.001, 0.2);
///     root.finish();                                     // unknown keys anywhere below root
///
/// `config::Writer` builds nested maps of scalars and numeric vectors and writes them as block
/// YAML that `Reader` (and other YAML 1.1/1.2 parsers) read back to the same values; doubles are
/// written with the shortest representation that round-trips exactly.
///
/// The YAML parser (yaml-cpp) is an implementation detail: this header does not include it.
#include <Eigen/Core>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace ommpc::config {

/// Limits on a configuration document, checked before it is parsed (the size) and in one linear
/// pass after (the nodes, with the duplicate-key check), so that a huge or hostile file fails
/// with a ConfigError naming the limit. Raise them through loadFile's / loadString's argument.
struct ReaderLimits {
  std::uintmax_t maxBytes = std::uintmax_t{4} << 20;  ///< file or text size: 4 MiB
  /// Keys, values and sequence entries of the document, each use of an alias counted again.
  long long maxNodes = 1'000'000;
};

namespace detail {
struct ReaderState;  // the parsed section and the keys asked for (defined in reader.cpp)
}  // namespace detail

class Reader {
 public:
  /// An empty section (no source): every getter leaves its default, finish() passes.
  Reader();
  ~Reader();
  Reader(const Reader&);
  Reader& operator=(const Reader&);
  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;

  /// Parses a file. ConfigError naming the file if it is not a regular file (a directory, FIFO
  /// or device is refused before opening), cannot be read or exceeds `limits`; with file and
  /// line on a YAML syntax error, a duplicate key (anywhere in the document), a second document
  /// ("---"), or a document whose top level is not a mapping.
  static Reader loadFile(const std::string& path, const ReaderLimits& limits = {});
  /// Parses text; `name` stands for the file name in messages.
  static Reader loadString(const std::string& text, const std::string& name = "<string>",
                           const ReaderLimits& limits = {});

  /// The sub-section `key`. Absent or null: an empty section (all defaults). Present but not a
  /// mapping: ConfigError. Marks `key` as known; this section's finish() also checks the child.
  Reader child(const std::string& key) const;

  /// Typed getters. They return true when the key is present (and `value` was set), false when
  /// it is absent (`value` untouched). Ranges are closed intervals [lo, hi]. Numbers must be
  /// finite; integers must be written without a fractional part.
  bool get(const std::string& key, double& value, double lo, double hi) const;
  bool get(const std::string& key, int& value, int lo, int hi) const;
  bool get(const std::string& key, std::uint64_t& value) const;
  /// true/false (also yes/no, on/off).
  bool get(const std::string& key, bool& value) const;
  /// A scalar; if `allowed` is not empty the value must be one of them.
  bool get(const std::string& key, std::string& value,
           const std::vector<std::string>& allowed = {}) const;
  /// A sequence of exactly 3 numbers, each in [lo, hi].
  bool get(const std::string& key, Eigen::Vector3d& value, double lo, double hi) const;
  /// A sequence of numbers, each in [lo, hi]; `size` >= 0 requires exactly that many, -1 any
  /// non-empty length (the vector is resized; not for real-time code). An empty entry — also a
  /// trailing comma, [1, 2, ], which YAML would drop silently — is an error.
  bool getVector(const std::string& key, Eigen::VectorXd& value, int size, double lo,
                 double hi) const;

  /// Throws ConfigError for the first key of this section, or of any section obtained from it
  /// through child(), that no getter, child() or has() asked for. Listing the known keys, with a
  /// "did you mean" for a close one (case-insensitive edit distance at most 1 for keys of up to
  /// 4 characters, 2 for longer ones) or the section where that key belongs.
  void finish() const;

  /// Throws a ConfigError located at `key` of this section ("file:line: path.key: message"),
  /// or at the section itself when `key` is empty. For checks that involve several values.
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  /// Whether `key` is present; marks it as known (for finish()), like the getters.
  bool has(const std::string& key) const;
  /// Whether `key` is present and a scalar (for a key that takes a word or a sequence, such as
  /// `drag: auto | [dx, dy, dz]`); marks it as known, like has().
  bool isScalar(const std::string& key) const;
  /// The keys present in this section, in document order.
  std::vector<std::string> keys() const;
  /// True when the section is absent or has no keys.
  bool empty() const;
  /// The file name (or the name given to loadString); empty for a default-constructed Reader.
  const std::string& source() const;
  /// The key path of this section, e.g. "plant.motor"; empty at the top level.
  const std::string& path() const;

 private:
  explicit Reader(std::shared_ptr<detail::ReaderState> impl);
  std::shared_ptr<detail::ReaderState> impl_;
};

class Writer {
 public:
  Writer();
  ~Writer();
  Writer(Writer&&) noexcept;
  Writer& operator=(Writer&&) noexcept;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// The sub-map `key`, created on first use (keys keep their first insertion order). The
  /// reference stays valid as long as this Writer lives.
  Writer& child(const std::string& key);
  /// Sets `key` to a value (replacing an earlier value of the same key).
  Writer& set(const std::string& key, double value);
  Writer& set(const std::string& key, int value);
  Writer& set(const std::string& key, std::uint64_t value);
  Writer& set(const std::string& key, bool value);
  Writer& set(const std::string& key, const std::string& value);
  Writer& set(const std::string& key, const char* value);
  Writer& set(const std::string& key, const Eigen::Vector3d& value);
  Writer& set(const std::string& key, const Eigen::VectorXd& value);

  /// Writes block YAML (two-space indentation, vectors as flow sequences). A non-empty header is
  /// written first as '#' comment lines.
  void write(std::ostream& os, const std::string& header = "") const;
  std::string str(const std::string& header = "") const;

  /// The text a double is written as: shortest exact round trip, always with a '.' or exponent
  /// so that YAML 1.1 parsers read a float (0.1, 2.0, 1.0e-05, .inf, .nan).
  static std::string formatDouble(double value);

 private:
  struct Impl;
  void writeBody(std::ostream& os, int indent) const;
  std::unique_ptr<Impl> impl_;
};

/// A seed from a command-line value: a non-negative 64-bit integer (an optional '+', no white
/// space), read as the YAML reader reads `sim.seed`. Otherwise ConfigError "<where>: expected a
/// seed in [0, 18446744073709551615], got '<text>'", the text quoted, escaped and truncated.
std::uint64_t parseSeed(std::string_view text, const std::string& where);

/// A configuration C (defaults, then C::read of the file's root) from the YAML file at `path`.
template <class C>
C loadFile(const std::string& path) {
  C c;
  c.read(Reader::loadFile(path));
  return c;
}

}  // namespace ommpc::config
