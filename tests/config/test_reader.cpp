// config::Reader and config::Writer: typed getters and defaults, every error kind naming file,
// line and full key path, unknown-key detection, and the Writer → Reader round trip (exact for
// doubles, including random bit patterns).
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <ommpc/config/reader.hpp>
#include <ommpc/errors.hpp>
#include <random>
#include <string>
#include <vector>

#include "support/config_error.hpp"

namespace ommpc::config {
namespace {

// 1-based number of the first line of `text` that contains `needle`.
int lineOf(const std::string& text, const std::string& needle) {
  const std::size_t pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  int line = 1;
  for (std::size_t i = 0; i < pos; ++i) line += text[i] == '\n';
  return line;
}

using ommpc::testing_support::configError;

// prefix + number (appended, not "literal" + std::string&&, on which GCC 12 warns falsely).
std::string key(const char* prefix, std::size_t i) {
  std::string s(prefix);
  s.append(std::to_string(i));
  return s;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

const std::string kDoc =
    "plant:\n"
    "  mass: 1.25\n"
    "  count: 7\n"
    "  enabled: yes\n"
    "  mode: realistic\n"
    "  inertia: [0.01, 0.02, 0.03]\n"
    "  gains:\n"
    "    - 1.5\n"
    "    - -2\n"
    "  seed: 18446744073709551615\n"
    "  motor:\n"
    "    tau_up: 0.015\n"
    "  empty:\n";

TEST(Reader, GettersReadValuesAndLeaveDefaultsForAbsentKeys) {
  const Reader root = Reader::loadString(kDoc, "quad.yaml");
  const Reader plant = root.child("plant");
  EXPECT_EQ(plant.path(), "plant");
  EXPECT_EQ(plant.source(), "quad.yaml");
  double mass = 0.0;
  EXPECT_TRUE(plant.get("mass", mass, 0.05, 100.0));
  EXPECT_EQ(mass, 1.25);
  int count = 0;
  EXPECT_TRUE(plant.get("count", count, 0, 10));
  EXPECT_EQ(count, 7);
  bool enabled = false;
  EXPECT_TRUE(plant.get("enabled", enabled));
  EXPECT_TRUE(enabled);
  std::string mode;
  EXPECT_TRUE(plant.get("mode", mode, {"ideal", "realistic"}));
  EXPECT_EQ(mode, "realistic");
  Eigen::Vector3d J = Eigen::Vector3d::Zero();
  EXPECT_TRUE(plant.get("inertia", J, 0.0, 1.0));
  EXPECT_EQ(J, Eigen::Vector3d(0.01, 0.02, 0.03));
  Eigen::VectorXd g;
  EXPECT_TRUE(plant.getVector("gains", g, -1, -10.0, 10.0));
  ASSERT_EQ(g.size(), 2);
  EXPECT_EQ(g[0], 1.5);
  EXPECT_EQ(g[1], -2.0);
  std::uint64_t seed = 0;
  EXPECT_TRUE(plant.get("seed", seed));
  EXPECT_EQ(seed, std::numeric_limits<std::uint64_t>::max());
  double tau = 0.0;
  EXPECT_TRUE(plant.child("motor").get("tau_up", tau, 0.0, 1.0));
  EXPECT_EQ(tau, 0.015);

  // Absent keys and sections: false, the default stays.
  double other = 3.5;
  EXPECT_FALSE(plant.get("absent", other, 0.0, 1.0));  // range not checked either
  EXPECT_EQ(other, 3.5);
  const Reader missing = plant.child("nothing_here");
  EXPECT_TRUE(missing.empty());
  EXPECT_EQ(missing.path(), "plant.nothing_here");
  int n = 42;
  EXPECT_FALSE(missing.get("n", n, 0, 1));
  EXPECT_EQ(n, 42);
  EXPECT_TRUE(plant.child("empty").empty());  // "empty:" (null) is an empty section
  EXPECT_NO_THROW(root.finish());
}

TEST(Reader, AnEmptyDocumentAndADefaultReaderHaveNoKeys) {
  const Reader a = Reader::loadString("", "e.yaml");
  EXPECT_TRUE(a.empty());
  EXPECT_NO_THROW(a.finish());
  const Reader b;
  double x = 1.0;
  EXPECT_FALSE(b.child("s").get("x", x, 0.0, 2.0));
  EXPECT_NO_THROW(b.finish());
  const Reader c = Reader::loadString("# only a comment\n", "c.yaml");
  EXPECT_TRUE(c.empty());
}

TEST(Reader, WrongTypeNamesFileLineAndKeyPath) {
  const std::string text =
      "plant:\n  mass: 1.1\n  motor:\n    tau_up: fast\n    n: 2.5\n    b: maybe\n"
      "    v: [1, 2]\n    w: 3\n    s: [a]\n    m: {a: 1}\n";
  const Reader motor = Reader::loadString(text, "quad.yaml").child("plant").child("motor");
  double d = 0.0;
  int i = 0;
  bool b = false;
  Eigen::Vector3d v;
  std::string s;
  const std::string L = "quad.yaml:";
  EXPECT_EQ(configError([&] { motor.get("tau_up", d, 0.0, 1.0); }),
            L + std::to_string(lineOf(text, "tau_up")) +
                ": plant.motor.tau_up: expected a number, got \"fast\"");
  EXPECT_EQ(configError([&] { motor.get("n", i, 0, 10); }),
            L + std::to_string(lineOf(text, "n: 2.5")) +
                ": plant.motor.n: expected an integer, got \"2.5\"");
  EXPECT_EQ(configError([&] { motor.get("b", b); }),
            L + std::to_string(lineOf(text, "b: maybe")) +
                ": plant.motor.b: expected true or false, got \"maybe\"");
  EXPECT_EQ(configError([&] { motor.get("v", v, 0.0, 9.0); }),
            L + std::to_string(lineOf(text, "v: [")) +
                ": plant.motor.v: expected a sequence of 3 numbers, got a sequence of 2");
  EXPECT_EQ(configError([&] { motor.get("w", v, 0.0, 9.0); }),
            L + std::to_string(lineOf(text, "w: 3")) +
                ": plant.motor.w: expected a sequence of 3 numbers, got \"3\"");
  EXPECT_TRUE(
      contains(configError([&] { motor.get("s", s); }), "plant.motor.s: expected a string"));
  EXPECT_TRUE(contains(configError([&] { motor.get("m", d, 0.0, 1.0); }), "got a mapping"));
  // A section that is not a mapping.
  EXPECT_EQ(configError([&] { motor.child("tau_up"); }),
            L + std::to_string(lineOf(text, "tau_up")) +
                ": plant.motor.tau_up: expected a section (a mapping of key: value), got \"fast\"");
}

TEST(Reader, ElementErrorsPointAtTheElementsLine) {
  const std::string text = "plant:\n  inertia:\n    - 0.01\n    - heavy\n    - 0.02\n";
  const Reader plant = Reader::loadString(text, "q.yaml").child("plant");
  Eigen::Vector3d J;
  EXPECT_EQ(configError([&] { plant.get("inertia", J, 0.0, 1.0); }),
            std::string("q.yaml:") + std::to_string(lineOf(text, "heavy")) +
                ": plant.inertia[1]: expected a number, got \"heavy\"");
  const std::string t2 = "plant:\n  inertia: [0.01, 5, 0.02]\n";
  EXPECT_EQ(configError([&] {
              Reader::loadString(t2, "q.yaml").child("plant").get("inertia", J, 0.0, 1.0);
            }),
            "q.yaml:2: plant.inertia[1] = 5 is out of range [0, 1]");
}

TEST(Reader, OutOfRangeAndNonFiniteValuesAreRejected) {
  const std::string text =
      "plant:\n  mass: -1\n  rate: 5\n  a: .inf\n  b: -.inf\n  c: .nan\n  d: 1e400\n";
  const Reader plant = Reader::loadString(text, "quad.yaml").child("plant");
  double d = 0.0;
  int i = 0;
  EXPECT_EQ(configError([&] { plant.get("mass", d, 0.05, 100.0); }),
            "quad.yaml:2: plant.mass = -1 is out of range [0.05, 100]");
  EXPECT_EQ(configError([&] { plant.get("rate", i, 100, 1000); }),
            "quad.yaml:3: plant.rate = 5 is out of range [100, 1000]");
  for (const char* key : {"a", "b", "c"}) {
    EXPECT_TRUE(contains(configError([&] { plant.get(key, d, -1e300, 1e300); }),
                         "expected a finite number"))
        << key;
  }
  EXPECT_TRUE(contains(configError([&] { plant.get("d", d, -1e300, 1e300); }), "plant.d"));
  EXPECT_EQ(d, 0.0);  // untouched by the failures
  // Boundaries are inclusive.
  EXPECT_NO_THROW(plant.get("mass", d, -1.0, 0.0));
  EXPECT_EQ(d, -1.0);
}

TEST(Reader, StringsOutsideTheAllowedSetListTheChoices) {
  const Reader r = Reader::loadString("sim:\n  plant: fast\n", "s.yaml").child("sim");
  std::string mode = "ideal";
  EXPECT_EQ(configError([&] {
              r.get("plant", mode, {"ideal", "realistic"});
            }),
            "s.yaml:2: sim.plant: 'fast' is not one of: ideal, realistic");
  EXPECT_EQ(mode, "ideal");
}

TEST(Reader, UnknownKeysAreReportedWithTheKnownOnes) {
  const std::string text =
      "plant:\n  mass: 1.1\n  inertia: [0.01, 0.01, 0.02]\n  motor:\n    tau_up: 0.01\n"
      "  motr:\n    tau_up: 0.02\n";
  const Reader root = Reader::loadString(text, "quad.yaml");
  const Reader plant = root.child("plant");
  double m = 0.0;
  Eigen::Vector3d J;
  plant.get("mass", m, 0.05, 100.0);
  plant.get("inertia", J, 0.0, 1.0);
  double tau = 0.0;
  plant.child("motor").get("tau_up", tau, 0.0, 1.0);
  const std::string msg = configError([&] { root.finish(); });
  EXPECT_EQ(msg, std::string("quad.yaml:") + std::to_string(lineOf(text, "motr")) +
                     ": unknown key 'plant.motr' (known: mass, inertia, motor; did you mean "
                     "'motor'?)");
  // The same through the section itself.
  EXPECT_EQ(configError([&] { plant.finish(); }), msg);

  // Unknown keys in nested sections are found from the root, too.
  const std::string t2 = "plant:\n  motor:\n    tau_up: 0.01\n    tua_down: 0.02\n";
  const Reader r2 = Reader::loadString(t2, "q2.yaml");
  r2.child("plant").child("motor").get("tau_up", tau, 0.0, 1.0);
  r2.child("plant").child("motor").get("tau_down", tau, 0.0, 1.0);
  const std::string m2 = configError([&] { r2.finish(); });
  EXPECT_TRUE(contains(m2, "q2.yaml:4: unknown key 'plant.motor.tua_down'")) << m2;
  EXPECT_TRUE(contains(m2, "did you mean 'tau_down'?")) << m2;

  // A top-level section nobody asked for.
  const Reader r3 = Reader::loadString("plant: {}\nextra: 1\n", "q3.yaml");
  r3.child("plant");
  EXPECT_TRUE(contains(configError([&] { r3.finish(); }), "q3.yaml:2: unknown key 'extra'"));
  // Everything read: no error.
  const Reader r4 = Reader::loadString("a: 1\n", "q4.yaml");
  int a = 0;
  r4.get("a", a, 0, 5);
  EXPECT_NO_THROW(r4.finish());
}

TEST(Reader, SyntaxErrorsNameFileAndLine) {
  const std::string text = "plant:\n  mass: 1.1\n  inertia: [0.01, 0.01\n  motor: {a: 1\n";
  const std::string msg = configError([&] { Reader::loadString(text, "bad.yaml"); });
  // "bad.yaml:<line>: YAML syntax error: ..."
  const std::string head = "bad.yaml:";
  ASSERT_EQ(msg.rfind(head, 0), 0u) << msg;
  const std::size_t colon = msg.find(':', head.size());
  ASSERT_NE(colon, std::string::npos) << msg;
  const std::string line = msg.substr(head.size(), colon - head.size());
  EXPECT_FALSE(line.empty());
  EXPECT_EQ(line.find_first_not_of("0123456789"), std::string::npos) << msg;
  EXPECT_EQ(msg.find(" YAML syntax error: ", colon), colon + 1) << msg;
  // A tab-indented or mis-indented mapping.
  const std::string t2 = "plant:\n  mass: 1.1\n    inertia: 2\n";
  const std::string m2 = configError([&] { Reader::loadString(t2, "bad2.yaml"); });
  EXPECT_TRUE(contains(m2, "bad2.yaml:3: YAML syntax error")) << m2;
}

TEST(Reader, DuplicateKeysAndNonMappingDocumentsAreErrors) {
  EXPECT_EQ(configError([] { Reader::loadString("a: 1\nb: 2\na: 3\n", "d.yaml"); }),
            "d.yaml:3: duplicate key 'a' (first at line 1)");
  // Anywhere in the document, at load (one linear pass), not only in the sections read.
  EXPECT_EQ(configError([] { Reader::loadString("s:\n  x: 1\n  x: 2\n", "d.yaml"); }),
            "d.yaml:3: duplicate key 's.x' (first at line 2)");
  EXPECT_TRUE(contains(configError([] { Reader::loadString("- 1\n- 2\n", "l.yaml"); }),
                       "l.yaml:1: expected a mapping"));
  EXPECT_TRUE(contains(configError([] { Reader::loadString("just text", "t.yaml"); }),
                       "t.yaml:1: expected a mapping"));
}

TEST(Reader, FilesAreReadAndUnreadableOnesNamed) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::filesystem::path file =
      dir / (std::string("ommpc_reader_test_") + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(file);
    out << "plant:\n  mass: oops\n";
  }
  const Reader r = Reader::loadFile(file.string());
  EXPECT_EQ(r.source(), file.string());
  double m = 0.0;
  EXPECT_EQ(configError([&] { r.child("plant").get("mass", m, 0.0, 10.0); }),
            file.string() + ":2: plant.mass: expected a number, got \"oops\"");
  std::filesystem::remove(file);
  const std::string missing = (dir / "ommpc_no_such_dir" / "none.yaml").string();
  const std::string msg = configError([&] { Reader::loadFile(missing); });
  EXPECT_TRUE(contains(msg, "cannot read configuration file '" + missing + "'")) << msg;
}

TEST(Reader, FailLocatesCrossFieldErrors) {
  const Reader s = Reader::loadString("motor:\n  a: 1\n  b: 2\n", "f.yaml").child("motor");
  EXPECT_EQ(configError([&] { s.fail("b", "must exceed a"); }), "f.yaml:3: motor.b: must exceed a");
  EXPECT_EQ(configError([&] { s.fail("", "inconsistent"); }), "f.yaml:2: motor: inconsistent");
}

// Reads `w`'s output back.
Reader readBack(const Writer& w) {
  return Reader::loadString(w.str("round trip"), "rt.yaml");
}

TEST(Writer, RoundTripGivesTheSameValues) {
  const double awkward[] = {0.1,
                            1.0 / 3.0,
                            -2.5e17,
                            1e-300,
                            5e-324,
                            std::numeric_limits<double>::max(),
                            -std::numeric_limits<double>::min(),
                            2.0,
                            -0.0,
                            123456789.125};
  Writer w;
  Writer& plant = w.child("plant");
  for (int i = 0; i < 10; ++i) plant.set(key("d", i), awkward[i]);
  plant.set("n", -17).set("yes_flag", true).set("no_flag", false);
  plant.set("seed", std::numeric_limits<std::uint64_t>::max());
  const std::string strings[] = {"realistic", "yes",   "a: b",       "with \"quote\" and \\",
                                 "",          "#x",    "tab\there",  "01",
                                 "-dash",     "naïve", "line\nbreak"};
  for (int i = 0; i < 11; ++i) plant.child("strings").set(key("s", i), strings[i]);
  plant.set("vec3", Eigen::Vector3d(0.1, -1e-9, 7.0));
  Eigen::VectorXd vx(5);
  vx << 1.0, 2.5, -3.0, 1e20, 0.3;
  plant.set("vecx", vx);
  plant.child("nested").child("deeper").set("k", 0.7);
  plant.child("empty");

  const Reader r = readBack(w);
  const Reader p = r.child("plant");
  for (int i = 0; i < 10; ++i) {
    double d = 99.0;
    ASSERT_TRUE(p.get(key("d", i), d, -std::numeric_limits<double>::max(),
                      std::numeric_limits<double>::max()));
    EXPECT_EQ(std::memcmp(&d, &awkward[i], sizeof d), 0) << i << " " << d;
  }
  int n = 0;
  p.get("n", n, -100, 100);
  EXPECT_EQ(n, -17);
  bool yes = false, no = true;
  p.get("yes_flag", yes);
  p.get("no_flag", no);
  EXPECT_TRUE(yes);
  EXPECT_FALSE(no);
  std::uint64_t seed = 0;
  p.get("seed", seed);
  EXPECT_EQ(seed, std::numeric_limits<std::uint64_t>::max());
  const Reader s = p.child("strings");
  for (int i = 0; i < 11; ++i) {
    std::string v = "unset";
    ASSERT_TRUE(s.get(key("s", i), v)) << i;
    EXPECT_EQ(v, strings[i]) << i;
  }
  Eigen::Vector3d v3;
  p.get("vec3", v3, -10.0, 10.0);
  EXPECT_EQ(v3, Eigen::Vector3d(0.1, -1e-9, 7.0));
  Eigen::VectorXd rx;
  p.getVector("vecx", rx, 5, -1e21, 1e21);
  EXPECT_EQ(rx, vx);
  double k = 0.0;
  p.child("nested").child("deeper").get("k", k, 0.0, 1.0);
  EXPECT_EQ(k, 0.7);
  EXPECT_TRUE(p.has("empty"));
  EXPECT_TRUE(p.child("empty").empty());
  EXPECT_NO_THROW(r.finish());  // every key written was read back
}

TEST(Writer, RandomDoublesRoundTripExactly) {
  std::mt19937_64 rng(7);
  Writer w;
  std::vector<double> values;
  while (values.size() < 300) {
    const std::uint64_t bits = rng();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    if (!std::isfinite(d)) continue;
    w.set(key("v", values.size()), d);
    values.push_back(d);
  }
  const Reader r = readBack(w);
  const double big = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < values.size(); ++i) {
    double d = 0.0;
    ASSERT_TRUE(r.get(key("v", i), d, -big, big));
    EXPECT_EQ(std::memcmp(&d, &values[i], sizeof d), 0) << values[i];
  }
}

// YAML 1.1's float pattern [-+]?([0-9][0-9_]*)?\.[0-9.]*([eE][-+][0-9]+)? (a '.' is required, an
// exponent needs a sign), checked by hand (std::regex trips GCC 12 warnings under sanitizers).
bool isYaml11Float(const std::string& s) {
  std::size_t i = 0;
  const auto digit = [&](std::size_t k) { return k < s.size() && s[k] >= '0' && s[k] <= '9'; };
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
  if (digit(i)) {
    while (digit(i) || (i < s.size() && s[i] == '_')) ++i;
  }
  if (i >= s.size() || s[i] != '.') return false;
  while (digit(i) || (i < s.size() && s[i] == '.')) ++i;
  if (i == s.size()) return true;
  if (s[i] != 'e' && s[i] != 'E') return false;
  ++i;
  if (i >= s.size() || (s[i] != '-' && s[i] != '+')) return false;
  ++i;
  if (!digit(i)) return false;
  while (digit(i)) ++i;
  return i == s.size();
}

TEST(Writer, DoublesAreYaml11Floats) {
  // YAML 1.1's float pattern needs a '.', and an exponent with a sign.
  const auto yaml11 = [](const std::string& s) { return isYaml11Float(s); };
  // The checker itself: what to_chars alone would write is not a YAML 1.1 float.
  EXPECT_FALSE(yaml11("1e-05"));
  EXPECT_FALSE(yaml11("2"));
  EXPECT_FALSE(yaml11("1.0e5"));
  EXPECT_TRUE(yaml11("1.0e-05"));
  EXPECT_TRUE(yaml11("-0.25"));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> e(-300.0, 300.0);
  for (int i = 0; i < 200; ++i) {
    const double x = (i % 2 ? -1.0 : 1.0) * std::pow(10.0, e(rng));
    const std::string s = Writer::formatDouble(x);
    EXPECT_TRUE(yaml11(s)) << s;
  }
  for (const double x : {0.0, 1.0, 100.0, 1e22, 5e-324}) {
    EXPECT_TRUE(yaml11(Writer::formatDouble(x))) << Writer::formatDouble(x);
  }
  EXPECT_EQ(Writer::formatDouble(std::numeric_limits<double>::infinity()), ".inf");
  EXPECT_EQ(Writer::formatDouble(std::nan("")), ".nan");
}

TEST(Writer, SettingAKeyAgainReplacesItInPlace) {
  Writer w;
  w.set("a", 1).set("b", 2).set("a", 3.5);
  EXPECT_EQ(w.str(), "a: 3.5\nb: 2\n");
  Writer empty;
  EXPECT_EQ(empty.str(), "{}\n");
  EXPECT_EQ(w.str("line one\nline two"), "# line one\n# line two\na: 3.5\nb: 2\n");
}

}  // namespace
TEST(ParseSeed, ReadsWhatTheYamlReaderReadsAndQuotesTheRest) {
  EXPECT_EQ(ommpc::config::parseSeed("12", "--seed"), 12u);
  EXPECT_EQ(ommpc::config::parseSeed("+7", "--seed"), 7u);
  EXPECT_EQ(ommpc::config::parseSeed("18446744073709551615", "--seed"),
            std::numeric_limits<std::uint64_t>::max());
  const auto error = [](const std::string& text) {
    try {
      (void)ommpc::config::parseSeed(text, "--seed");
    } catch (const ommpc::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  for (const std::string bad : {"", "-1", "18446744073709551616", " 3", "3 ", "0x10", "1e3"})
    EXPECT_NE(error(bad).find("--seed: expected a seed in [0, 18446744073709551615]"),
              std::string::npos)
        << bad;
  // control bytes and quotes are escaped, long text is cut: the message is one printable line
  const std::string m = error("4\x1b[31m'\n" + std::string(100, '9'));
  EXPECT_NE(m.find("\\x1B[31m\\'\\n"), std::string::npos) << m;
  EXPECT_EQ(m.find('\x1b'), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  EXPECT_NE(m.find("bytes)"), std::string::npos) << m;
}

}  // namespace ommpc::config
