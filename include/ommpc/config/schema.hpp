#pragma once
/// \file schema.hpp
/// One table per configuration struct — key, member, range, help — that serves reading (with
/// the Reader's file:line messages), validating a struct built in code, writing it back, and
/// listing the keys (`ommpc sim pendulum --keys`). Each key is written once:
///
///   struct MyConfig { double dt = 0.01; int horizon = 30; std::string scheme = "midpoint"; };
///   inline const config::Schema<MyConfig> kMySchema{
///       {"mpc", "dt", &MyConfig::dt, 1e-4, 1.0, "prediction step, s"},
///       {"mpc", "horizon", &MyConfig::horizon, 1, 1000, "prediction steps N"},
///       {"mpc", "scheme", &MyConfig::scheme, {"euler", "midpoint"}, "discrete model"}};
///   kMySchema.read(config::Reader::loadFile(path), cfg);   // then root.finish()
///   kMySchema.validate(cfg, "MyConfig");                    // the same ranges, for code
///   kMySchema.write(writer, cfg);
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"

namespace ommpc::config {

template <class C>
struct Field {
  using Member =
      std::variant<double C::*, int C::*, bool C::*, std::string C::*, std::uint64_t C::*>;
  std::string section;  ///< "" for the top level
  std::string key;
  Member member;
  double lo = 0.0, hi = 0.0;              ///< closed range of numbers
  std::vector<std::string> choices = {};  ///< allowed strings (empty: any)
  std::string help;

  Field(std::string s, std::string k, double C::*m, double l, double h, std::string text)
      : section(std::move(s)), key(std::move(k)), member(m), lo(l), hi(h), help(std::move(text)) {}
  Field(std::string s, std::string k, int C::*m, int l, int h, std::string text)
      : section(std::move(s)), key(std::move(k)), member(m), lo(l), hi(h), help(std::move(text)) {}
  Field(std::string s, std::string k, bool C::*m, std::string text)
      : section(std::move(s)), key(std::move(k)), member(m), help(std::move(text)) {}
  Field(std::string s, std::string k, std::uint64_t C::*m, std::string text)
      : section(std::move(s)), key(std::move(k)), member(m), help(std::move(text)) {}
  Field(std::string s, std::string k, std::string C::*m, std::vector<std::string> allowed,
        std::string text)
      : section(std::move(s)),
        key(std::move(k)),
        member(m),
        choices(std::move(allowed)),
        help(std::move(text)) {}

  std::string path() const { return section.empty() ? key : section + "." + key; }
  /// The field's current value in `c` as YAML text.
  std::string valueText(const C& c) const {
    return std::visit(
        [&](auto mp) -> std::string {
          using V = std::remove_cvref_t<decltype(c.*mp)>;
          if constexpr (std::is_same_v<V, double>) {
            return Writer::formatDouble(c.*mp);
          } else if constexpr (std::is_same_v<V, bool>) {
            return c.*mp ? "true" : "false";
          } else if constexpr (std::is_same_v<V, std::string>) {
            return c.*mp;
          } else {
            return std::to_string(c.*mp);
          }
        },
        member);
  }
  /// "[lo, hi]", "one of a, b" or "".
  std::string rangeText() const {
    std::ostringstream os;
    if (std::holds_alternative<double C::*>(member)) {
      os << '[' << Writer::formatDouble(lo) << ", " << Writer::formatDouble(hi) << ']';
    } else if (std::holds_alternative<int C::*>(member)) {
      os << '[' << static_cast<long long>(lo) << ", " << static_cast<long long>(hi) << ']';
    } else if (!choices.empty()) {
      for (std::size_t i = 0; i < choices.size(); ++i) os << (i ? " | " : "") << choices[i];
    }
    return os.str();
  }
};

template <class C>
class Schema {
 public:
  Schema(std::initializer_list<Field<C>> fields) : fields_(fields) {}
  const std::vector<Field<C>>& fields() const { return fields_; }

  /// Reads every field present under `root` (ranges and choices checked, file:line in the
  /// message); absent keys keep c's values. The caller calls root.finish() for unknown keys.
  void read(const Reader& root, C& c) const {
    for (const Field<C>& f : fields_) {
      const Reader sec = f.section.empty() ? root : root.child(f.section);
      std::visit(
          [&](auto mp) {
            using V = std::remove_cvref_t<decltype(c.*mp)>;
            if constexpr (std::is_same_v<V, double>) {
              sec.get(f.key, c.*mp, f.lo, f.hi);
            } else if constexpr (std::is_same_v<V, int>) {
              sec.get(f.key, c.*mp, static_cast<int>(f.lo), static_cast<int>(f.hi));
            } else if constexpr (std::is_same_v<V, std::string>) {
              sec.get(f.key, c.*mp, f.choices);
            } else {
              sec.get(f.key, c.*mp);
            }
          },
          f.member);
    }
  }
  /// The same ranges and choices for a struct built in code: ConfigError naming `what` and the
  /// key ("pendulum config: mpc.horizon = 0 is out of range [1, 1000]").
  void validate(const C& c, const std::string& what) const {
    for (const Field<C>& f : fields_) {
      std::visit(
          [&](auto mp) {
            using V = std::remove_cvref_t<decltype(c.*mp)>;
            if constexpr (std::is_same_v<V, double> || std::is_same_v<V, int>) {
              const double v = static_cast<double>(c.*mp);
              if (!(std::isfinite(v) && v >= f.lo && v <= f.hi))
                throw ConfigError(what + ": " + f.path() + " = " + f.valueText(c) +
                                  " is out of range " + f.rangeText());
            } else if constexpr (std::is_same_v<V, std::string>) {
              if (f.choices.empty()) return;
              for (const auto& ch : f.choices)
                if (ch == c.*mp) return;
              throw ConfigError(what + ": " + f.path() + " = '" + c.*mp + "' is not one of " +
                                f.rangeText());
            }
          },
          f.member);
    }
  }
  void write(Writer& w, const C& c) const {
    for (const Field<C>& f : fields_) {
      Writer& sec = f.section.empty() ? w : w.child(f.section);
      std::visit([&](auto mp) { sec.set(f.key, c.*mp); }, f.member);
    }
  }
  /// One line per key: path, default (c's value), range, help, in aligned columns.
  std::string describe(const C& c) const {
    std::size_t wp = 0, wv = 0, wr = 0;
    for (const Field<C>& f : fields_) {
      wp = std::max(wp, f.path().size());
      wv = std::max(wv, f.valueText(c).size());
      wr = std::max(wr, f.rangeText().size());
    }
    std::ostringstream os;
    for (const Field<C>& f : fields_) {
      const std::string p = f.path(), v = f.valueText(c), r = f.rangeText();
      os << p << std::string(wp + 2 - p.size(), ' ') << v << std::string(wv + 2 - v.size(), ' ')
         << r << std::string(wr + 2 - r.size(), ' ') << f.help << '\n';
    }
    return os.str();
  }

 private:
  std::vector<Field<C>> fields_;
};

}  // namespace ommpc::config
