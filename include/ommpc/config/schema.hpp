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
///
/// Members may be numbers, booleans, strings (optionally one of a list), enums (written as one
/// of a list of names, enumerator i = name i), and fixed-size vectors of doubles
/// (Eigen::Matrix<double, N, 1>, each element in [lo, hi]). A section is a dotted path
/// ("plant.motor"). A struct member with its own schema is added with nest(), under a section;
/// a key that fits none of these (`drag: auto | [dx, dy, dz]`) is a Custom field: its own read
/// and write, in its place in the table (and in --keys), no range check in validate().
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <sstream>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"

namespace ommpc::config {

/// A vector as YAML flow text, "[0.1, 2.0]" (the numbers as Writer writes them).
inline std::string formatVector(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::ostringstream os;
  os << '[';
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << Writer::formatDouble(v[i]);
  os << ']';
  return os.str();
}

namespace schema_detail {
// How a field reaches its member in a C, possibly through nested structs (nest()). The getters
// only locate the member; const access goes through them with a const_cast.
template <class C, class T>
struct MemberRef {
  std::function<T&(C&)> get;
};
template <class C>
struct VectorRef {
  std::function<Eigen::Ref<Eigen::VectorXd>(C&)> get;
  int size = 0;
};
template <class C>
struct EnumRef {
  std::function<int(const C&)> get;
  std::function<void(C&, int)> set;
};
}  // namespace schema_detail

template <class C>
struct Field {
  /// A key with its own read and write (section, key, struct); `text` is its value for
  /// describe(), `range` the range column. validate() leaves it to the struct's own checks.
  struct Custom {
    std::function<void(const Reader&, const std::string&, C&)> read;
    std::function<void(Writer&, const std::string&, const C&)> write;
    std::function<std::string(const C&)> text;
    std::string range;
  };
  template <class T>
  using Ref = schema_detail::MemberRef<C, T>;
  using Member =
      std::variant<Ref<double>, Ref<int>, Ref<bool>, Ref<std::string>, Ref<std::uint64_t>,
                   schema_detail::VectorRef<C>, schema_detail::EnumRef<C>, Custom>;
  std::string section;  ///< "" for the top level; dotted for nested sections ("plant.motor")
  std::string key;
  Member member;
  double lo = 0.0, hi = 0.0;              ///< closed range of numbers (of each vector element)
  std::vector<std::string> choices = {};  ///< allowed strings (empty: any), enum names
  std::string help;

  Field(std::string s, std::string k, double C::*m, double l, double h, std::string text)
      : Field(std::move(s), std::move(k), direct(m), std::move(text), l, h) {}
  Field(std::string s, std::string k, int C::*m, int l, int h, std::string text)
      : Field(std::move(s), std::move(k), direct(m), std::move(text), l, h) {}
  Field(std::string s, std::string k, bool C::*m, std::string text)
      : Field(std::move(s), std::move(k), direct(m), std::move(text)) {}
  Field(std::string s, std::string k, std::uint64_t C::*m, std::string text)
      : Field(std::move(s), std::move(k), direct(m), std::move(text)) {}
  Field(std::string s, std::string k, std::string C::*m, std::vector<std::string> allowed,
        std::string text)
      : Field(std::move(s), std::move(k), direct(m), std::move(text), 0.0, 0.0,
              std::move(allowed)) {}
  /// A fixed-size vector, every element in [l, h]: a sequence of exactly N numbers.
  template <int N, int O, int MR, int MC>
  Field(std::string s, std::string k, Eigen::Matrix<double, N, 1, O, MR, MC> C::*m, double l,
        double h, std::string text)
      : Field(std::move(s), std::move(k),
              schema_detail::VectorRef<C>{[m](C& c) -> Eigen::Ref<Eigen::VectorXd> { return c.*m; },
                                          N},
              std::move(text), l, h) {
    static_assert(N > 0, "a schema vector has a fixed size");
  }
  /// An enum written as one of `names` (enumerator i is names[i]).
  template <class E>
  requires std::is_enum_v<E> Field(std::string s, std::string k, E C::*m,
                                   std::vector<std::string> names, std::string text)
      : Field(std::move(s), std::move(k),
              schema_detail::EnumRef<C>{[m](const C& c) { return static_cast<int>(c.*m); },
                                        [m](C& c, int i) { c.*m = static_cast<E>(i); }},
              std::move(text), 0.0, 0.0, std::move(names)) {}
  Field(std::string s, std::string k, Custom custom, std::string text)
      : Field(std::move(s), std::move(k), Member(std::move(custom)), std::move(text)) {}
  /// `f` of a member struct S, moved under `prefix` (see Schema::nest).
  template <class S>
  Field(const std::string& prefix, S C::*m, const Field<S>& f)
      : Field(join(prefix, f.section), f.key,
              std::visit([m](const auto& a) { return compose(m, a); }, f.member), f.help, f.lo,
              f.hi, f.choices) {}

  std::string path() const { return section.empty() ? key : section + "." + key; }
  /// The field's current value in `c` as YAML text.
  std::string valueText(const C& c) const {
    C& m = const_cast<C&>(c);  // the getters only locate the member
    return std::visit(
        [&](const auto& a) -> std::string {
          using A = std::remove_cvref_t<decltype(a)>;
          if constexpr (std::is_same_v<A, Ref<double>>) {
            return Writer::formatDouble(a.get(m));
          } else if constexpr (std::is_same_v<A, Ref<bool>>) {
            return a.get(m) ? "true" : "false";
          } else if constexpr (std::is_same_v<A, Ref<std::string>>) {
            return a.get(m);
          } else if constexpr (std::is_same_v<A, schema_detail::VectorRef<C>>) {
            return formatVector(a.get(m));
          } else if constexpr (std::is_same_v<A, schema_detail::EnumRef<C>>) {
            const int i = a.get(c);
            return i >= 0 && i < static_cast<int>(choices.size()) ? choices[i] : std::to_string(i);
          } else if constexpr (std::is_same_v<A, Custom>) {
            return a.text(c);
          } else {
            return std::to_string(a.get(m));
          }
        },
        member);
  }
  /// "[lo, hi]", "3 x [lo, hi]" (vectors), "a | b" or "".
  std::string rangeText() const {
    std::ostringstream os;
    if (std::holds_alternative<Ref<double>>(member)) {
      os << intervalText();
    } else if (const auto* v = std::get_if<schema_detail::VectorRef<C>>(&member)) {
      os << v->size << " x " << intervalText();
    } else if (std::holds_alternative<Ref<int>>(member)) {
      os << '[' << static_cast<long long>(lo) << ", " << static_cast<long long>(hi) << ']';
    } else if (const auto* x = std::get_if<Custom>(&member)) {
      os << x->range;
    } else if (!choices.empty()) {
      for (std::size_t i = 0; i < choices.size(); ++i) os << (i ? " | " : "") << choices[i];
    }
    return os.str();
  }

  /// "[lo, hi]" as doubles.
  std::string intervalText() const {
    std::ostringstream os;
    os << '[' << Writer::formatDouble(lo) << ", " << Writer::formatDouble(hi) << ']';
    return os.str();
  }
  static std::string join(const std::string& a, const std::string& b) {
    return a.empty() ? b : b.empty() ? a : a + "." + b;
  }

 private:
  Field(std::string s, std::string k, Member m, std::string text, double l = 0.0, double h = 0.0,
        std::vector<std::string> allowed = {})
      : section(std::move(s)),
        key(std::move(k)),
        member(std::move(m)),
        lo(l),
        hi(h),
        choices(std::move(allowed)),
        help(std::move(text)) {}
  template <class T>
  static Member direct(T C::*m) {
    return Ref<T>{[m](C& c) -> T& { return c.*m; }};
  }
  template <class S, class T>
  static Member compose(S C::*m, const schema_detail::MemberRef<S, T>& a) {
    return Ref<T>{[m, g = a.get](C& c) -> T& { return g(c.*m); }};
  }
  template <class S>
  static Member compose(S C::*m, const schema_detail::VectorRef<S>& a) {
    return schema_detail::VectorRef<C>{
        [m, g = a.get](C& c) -> Eigen::Ref<Eigen::VectorXd> { return g(c.*m); }, a.size};
  }
  template <class S>
  static Member compose(S C::*m, const schema_detail::EnumRef<S>& a) {
    return schema_detail::EnumRef<C>{[m, g = a.get](const C& c) { return g(c.*m); },
                                     [m, s = a.set](C& c, int i) { s(c.*m, i); }};
  }
  template <class S>
  static Member compose(S C::*m, const typename Field<S>::Custom& a) {
    return Custom{[m, r = a.read](const Reader& s, const std::string& k, C& c) { r(s, k, c.*m); },
                  [m, w = a.write](Writer& s, const std::string& k, const C& c) { w(s, k, c.*m); },
                  [m, t = a.text](const C& c) { return t(c.*m); }, a.range};
  }
  template <class>
  friend struct Field;
};

template <class C>
class Schema {
 public:
  Schema(std::initializer_list<Field<C>> fields) : fields_(fields) {}
  const std::vector<Field<C>>& fields() const { return fields_; }

  /// Appends the fields of `sub` (the schema of the member struct `member`) under `section`.
  /// With `subRead` (e.g. &S::read, which also checks its section's unknown keys and its
  /// cross-field rules), read() hands the section, when present, to it instead of reading
  /// those fields one by one; write, validate and describe go through the fields either way.
  template <class S>
  Schema& nest(const std::string& section, S C::*member, const Schema<S>& sub,
               void (S::*subRead)(const Reader&) = nullptr) {
    const std::size_t begin = fields_.size();
    for (const Field<S>& f : sub.fields_) fields_.emplace_back(section, member, f);
    for (const auto& d : sub.delegates_)
      delegates_.push_back({begin + d.begin, begin + d.end, Field<C>::join(section, d.section),
                            [member, r = d.read](const Reader& s, C& c) { r(s, c.*member); }});
    if (subRead)
      delegates_.push_back({begin, fields_.size(), section,
                            [member, subRead](const Reader& s, C& c) { (c.*member.*subRead)(s); }});
    return *this;
  }

  /// Reads every field present under `root` (ranges and choices checked, file:line in the
  /// message); absent keys keep c's values. The caller calls root.finish() for unknown keys.
  void read(const Reader& root, C& c) const {
    for (std::size_t i = 0; i < fields_.size();) {
      // The outermost delegate starting here (one over no fields has nothing to read).
      const Delegate* d = nullptr;
      for (const Delegate& e : delegates_)
        if (e.begin == i && e.end > i && (!d || e.end > d->end)) d = &e;
      if (d) {
        const std::size_t dot = d->section.rfind('.');
        const Reader parent =
            dot == std::string::npos ? root : sectionOf(root, d->section.substr(0, dot));
        const std::string key = dot == std::string::npos ? d->section : d->section.substr(dot + 1);
        if (parent.has(key)) d->read(parent.child(key), c);
        i = d->end;
        continue;
      }
      const Field<C>& f = fields_[i++];
      readField(f, sectionOf(root, f.section), c);
    }
  }
  /// The same ranges and choices for a struct built in code: ConfigError naming `what` and the
  /// key ("pendulum config: mpc.horizon = 0 is out of range [1, 1000]"); `prefix` goes before
  /// each key ("mpc." for a struct read from section mpc).
  void validate(const C& c, const std::string& what, const std::string& prefix = "") const {
    for (const Field<C>& f : fields_) {
      const auto out = [&](const std::string& at, const std::string& value) {
        const bool vector = std::holds_alternative<schema_detail::VectorRef<C>>(f.member);
        throw ConfigError(what + ": " + prefix + at + " = " + value + " is out of range " +
                          (vector ? f.intervalText() : f.rangeText()));
      };
      const auto inRange = [&](double v) { return std::isfinite(v) && v >= f.lo && v <= f.hi; };
      C& m = const_cast<C&>(c);  // the getters only locate the member
      std::visit(
          [&](const auto& a) {
            using A = std::remove_cvref_t<decltype(a)>;
            if constexpr (std::is_same_v<A, typename Field<C>::template Ref<double>> ||
                          std::is_same_v<A, typename Field<C>::template Ref<int>>) {
              if (!inRange(static_cast<double>(a.get(m)))) out(f.path(), f.valueText(c));
            } else if constexpr (std::is_same_v<A, schema_detail::VectorRef<C>>) {
              const Eigen::Ref<Eigen::VectorXd> v = a.get(m);
              for (Eigen::Index i = 0; i < v.size(); ++i)
                if (!inRange(v[i]))
                  out(f.path() + "[" + std::to_string(i) + "]", Writer::formatDouble(v[i]));
            } else if constexpr (std::is_same_v<A, schema_detail::EnumRef<C>>) {
              const int i = a.get(c);
              if (i < 0 || i >= static_cast<int>(f.choices.size()))
                throw ConfigError(what + ": " + prefix + f.path() + " = " + std::to_string(i) +
                                  " is not one of " + f.rangeText());
            } else if constexpr (std::is_same_v<A, typename Field<C>::template Ref<std::string>>) {
              if (f.choices.empty()) return;
              for (const auto& ch : f.choices)
                if (ch == a.get(m)) return;
              throw ConfigError(what + ": " + prefix + f.path() + " = '" + a.get(m) +
                                "' is not one of " + f.rangeText());
            }
          },
          f.member);
    }
  }
  void write(Writer& w, const C& c) const {
    for (const Field<C>& f : fields_) {
      Writer& sec = sectionOf(w, f.section);
      C& m = const_cast<C&>(c);  // the getters only locate the member
      std::visit(
          [&](const auto& a) {
            using A = std::remove_cvref_t<decltype(a)>;
            if constexpr (std::is_same_v<A, schema_detail::VectorRef<C>>) {
              sec.set(f.key, Eigen::VectorXd(a.get(m)));
            } else if constexpr (std::is_same_v<A, schema_detail::EnumRef<C>>) {
              sec.set(f.key, f.valueText(c));
            } else if constexpr (std::is_same_v<A, typename Field<C>::Custom>) {
              a.write(sec, f.key, c);
            } else {
              sec.set(f.key, a.get(m));
            }
          },
          f.member);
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
  struct Delegate {
    std::size_t begin, end;  ///< the fields [begin, end) it reads
    std::string section;
    std::function<void(const Reader&, C&)> read;
  };
  static Reader sectionOf(const Reader& root, const std::string& path) {
    Reader r = root;
    for (std::size_t a = 0; a < path.size();) {
      const std::size_t b = std::min(path.find('.', a), path.size());
      r = r.child(path.substr(a, b - a));
      a = b + 1;
    }
    return r;
  }
  static Writer& sectionOf(Writer& root, const std::string& path) {
    Writer* w = &root;
    for (std::size_t a = 0; a < path.size();) {
      const std::size_t b = std::min(path.find('.', a), path.size());
      w = &w->child(path.substr(a, b - a));
      a = b + 1;
    }
    return *w;
  }
  static void readField(const Field<C>& f, const Reader& sec, C& c) {
    std::visit(
        [&](const auto& a) {
          using A = std::remove_cvref_t<decltype(a)>;
          if constexpr (std::is_same_v<A, typename Field<C>::template Ref<double>>) {
            sec.get(f.key, a.get(c), f.lo, f.hi);
          } else if constexpr (std::is_same_v<A, typename Field<C>::template Ref<int>>) {
            sec.get(f.key, a.get(c), static_cast<int>(f.lo), static_cast<int>(f.hi));
          } else if constexpr (std::is_same_v<A, typename Field<C>::template Ref<std::string>>) {
            sec.get(f.key, a.get(c), f.choices);
          } else if constexpr (std::is_same_v<A, schema_detail::VectorRef<C>>) {
            Eigen::VectorXd v;
            if (sec.getVector(f.key, v, a.size, f.lo, f.hi)) a.get(c) = v;
          } else if constexpr (std::is_same_v<A, schema_detail::EnumRef<C>>) {
            std::string name;
            if (sec.get(f.key, name, f.choices)) {
              const auto it = std::find(f.choices.begin(), f.choices.end(), name);
              a.set(c, static_cast<int>(it - f.choices.begin()));
            }
          } else if constexpr (std::is_same_v<A, typename Field<C>::Custom>) {
            a.read(sec, f.key, c);
          } else {
            sec.get(f.key, a.get(c));
          }
        },
        f.member);
  }

  std::vector<Field<C>> fields_;
  std::vector<Delegate> delegates_;
  template <class>
  friend class Schema;
};

}  // namespace ommpc::config
