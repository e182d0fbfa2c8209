// config::Schema's field kinds beyond scalars: fixed-size vectors (in range, out of range, wrong
// size, each message naming file, line and key), enums as names, nested sections (dotted paths
// and nest(), with and without the member struct's own read()), custom keys; read → write →
// read round trips, validate() naming the key of a struct built in code, and describe().
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <ommpc/config/reader.hpp>
#include <ommpc/config/schema.hpp>
#include <ommpc/errors.hpp>
#include <string>

namespace ommpc::config {
namespace {

enum class Mode { Slow, Fast };

struct Inner {
  double gain = 1.0;
  Eigen::Vector2d offset = Eigen::Vector2d(0.5, -0.5);
  Mode mode = Mode::Slow;
  void read(const Reader& s);  // the schema, unknown keys, and gain < 5 (a cross-field rule)
};

const Schema<Inner>& innerSchema() {
  static const Schema<Inner> s{{"", "gain", &Inner::gain, 0.0, 10.0, "a gain"},
                               {"", "offset", &Inner::offset, -1.0, 1.0, "an offset"},
                               {"", "mode", &Inner::mode, {"slow", "fast"}, "a mode"}};
  return s;
}

void Inner::read(const Reader& s) {
  innerSchema().read(s, *this);
  s.finish();
  if (!(gain < 5.0)) s.fail("gain", "must be below 5");
}

struct Outer {
  int steps = 10;
  Eigen::Vector3d axis = Eigen::Vector3d(0.0, 0.0, 1.0);
  Eigen::Matrix<double, 9, 1> weights = Eigen::Matrix<double, 9, 1>::Ones();
  Eigen::Vector4d r = Eigen::Vector4d::Constant(2.0);
  bool hasLimit = false;  // key `limit`, absent: none (a custom key)
  double limit = 0.0;
  Inner inner;     // section top.inner, read field by field
  Inner delegate;  // section top.delegate, read by Inner::read
};

const Schema<Outer>& outerSchema() {
  static const Schema<Outer> schema = [] {
    const Field<Outer>::Custom limit{
        [](const Reader& s, const std::string& k, Outer& o) {
          if (s.get(k, o.limit, 0.0, 100.0)) o.hasLimit = true;
        },
        [](Writer& w, const std::string& k, const Outer& o) {
          if (o.hasLimit) w.set(k, o.limit);
        },
        [](const Outer& o) { return o.hasLimit ? Writer::formatDouble(o.limit) : "none"; },
        "[0.0, 100.0]"};
    Schema<Outer> s{{"top", "steps", &Outer::steps, 1, 100, "steps"},
                    {"top", "axis", &Outer::axis, -1.0, 1.0, "an axis"},
                    {"top.deep", "weights", &Outer::weights, 0.0, 1e3, "nine weights"},
                    {"top", "limit", limit, "a limit (absent: none)"},
                    {"top", "r", &Outer::r, 0.0, 10.0, "four weights"}};
    s.nest("top.inner", &Outer::inner, innerSchema());
    s.nest("top.delegate", &Outer::delegate, innerSchema(), &Inner::read);
    return s;
  }();
  return schema;
}

Outer readOuter(const std::string& text) {
  Outer o;
  const Reader root = Reader::loadString(text, "s.yaml");
  outerSchema().read(root, o);
  root.finish();
  return o;
}

std::string readError(const std::string& text) {
  try {
    readOuter(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

template <class F>
std::string validateError(F&& change) {
  Outer o;
  change(o);
  try {
    outerSchema().validate(o, "Outer");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Schema, VectorsReadInRange) {
  const Outer o = readOuter(
      "top:\n  axis: [0.5, 0, -1]\n  r: [1, 2, 3, 4]\n  deep:\n"
      "    weights: [1, 2, 3, 4, 5, 6, 7, 8, 9]\n");
  EXPECT_EQ(o.axis, Eigen::Vector3d(0.5, 0.0, -1.0));
  EXPECT_EQ(o.r, Eigen::Vector4d(1.0, 2.0, 3.0, 4.0));
  for (int i = 0; i < 9; ++i) EXPECT_EQ(o.weights[i], i + 1.0);
  EXPECT_EQ(o.steps, 10);  // absent: the default
  EXPECT_EQ(o.inner.offset, Eigen::Vector2d(0.5, -0.5));
}

TEST(Schema, VectorErrorsNameFileLineAndKey) {
  EXPECT_EQ(readError("top:\n  axis: [0, 2, 0]\n"),
            "s.yaml:2: top.axis[1] = 2 is out of range [-1, 1]");
  EXPECT_EQ(readError("top:\n  steps: 3\n  deep:\n    weights: [1, 2]\n"),
            "s.yaml:4: top.deep.weights: expected a sequence of 9 numbers, got a sequence of 2");
  EXPECT_EQ(readError("top:\n  inner:\n    offset: 0.5\n"),
            "s.yaml:3: top.inner.offset: expected a sequence of 2 numbers, got \"0.5\"");
  EXPECT_EQ(readError("top:\n  r: [1, 2, 3, 40]\n"),
            "s.yaml:2: top.r[3] = 40 is out of range [0, 10]");
}

TEST(Schema, NestedSectionsEnumsAndCustomKeysRead) {
  const Outer o = readOuter(
      "top:\n  limit: 7\n  inner:\n    gain: 2.5\n    offset: [0.1, 0.2]\n    mode: fast\n"
      "  delegate:\n    mode: fast\n");
  EXPECT_EQ(o.inner.gain, 2.5);
  EXPECT_EQ(o.inner.offset, Eigen::Vector2d(0.1, 0.2));
  EXPECT_EQ(o.inner.mode, Mode::Fast);
  EXPECT_EQ(o.delegate.mode, Mode::Fast);
  EXPECT_TRUE(o.hasLimit);
  EXPECT_EQ(o.limit, 7.0);
  EXPECT_FALSE(readOuter("top:\n  steps: 2\n").hasLimit);
  EXPECT_EQ(readError("top:\n  inner:\n    mode: medium\n"),
            "s.yaml:3: top.inner.mode: 'medium' is not one of: slow, fast");
  EXPECT_EQ(readError("top:\n  inner:\n    gian: 1\n")
                .rfind("s.yaml:3: unknown key 'top.inner.gian' (known: gain, offset, mode", 0),
            0u)
      << readError("top:\n  inner:\n    gian: 1\n");
  EXPECT_EQ(readError("top:\n  limit: -1\n"), "s.yaml:2: top.limit = -1 is out of range [0, 100]");
  // The delegated section: Inner::read's own checks, located; the plain nest has no such rule.
  EXPECT_EQ(readError("top:\n  delegate:\n    gain: 7\n"),
            "s.yaml:3: top.delegate.gain: must be below 5");
  EXPECT_EQ(readOuter("top:\n  inner:\n    gain: 7\n").inner.gain, 7.0);
}

TEST(Schema, WriteReadRoundTripThroughNestedSections) {
  Outer a;
  a.steps = 42;
  a.axis = Eigen::Vector3d(0.1, -0.2, 0.3);
  a.weights[4] = 123.25;
  a.r = Eigen::Vector4d(0.5, 1.5, 2.5, 3.5);
  a.hasLimit = true;
  a.limit = 0.1;
  a.inner.gain = 9.5;
  a.inner.offset = Eigen::Vector2d(-1.0, 1.0 / 3.0);
  a.inner.mode = Mode::Fast;
  a.delegate.gain = 4.0;
  a.delegate.mode = Mode::Fast;
  Writer w;
  outerSchema().write(w, a);
  const std::string text = w.str();
  EXPECT_NE(text.find("top:\n  steps: 42\n  axis: [0.1, -0.2, 0.3]\n  deep:\n    weights: ["),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("\n  inner:\n    gain: 9.5\n    offset: [-1.0, "), std::string::npos) << text;
  EXPECT_NE(text.find("    mode: fast\n"), std::string::npos) << text;
  const Outer b = readOuter(text);
  EXPECT_EQ(b.steps, a.steps);
  EXPECT_EQ(b.axis, a.axis);
  EXPECT_EQ(b.weights, a.weights);
  EXPECT_EQ(b.r, a.r);
  EXPECT_TRUE(b.hasLimit);
  EXPECT_EQ(b.limit, a.limit);
  EXPECT_EQ(b.inner.gain, a.inner.gain);
  EXPECT_EQ(b.inner.offset, a.inner.offset);  // exact: shortest round-trip doubles
  EXPECT_EQ(b.inner.mode, Mode::Fast);
  EXPECT_EQ(b.delegate.gain, 4.0);
  EXPECT_EQ(b.delegate.mode, Mode::Fast);
  Writer again;
  outerSchema().write(again, b);
  EXPECT_EQ(again.str(), text);
  // An absent custom key is not written.
  Writer none;
  outerSchema().write(none, Outer());
  EXPECT_EQ(none.str().find("limit"), std::string::npos) << none.str();
}

TEST(Schema, ValidateNamesTheKeyOfAStructBuiltInCode) {
  EXPECT_EQ(validateError([](Outer&) {}), "(no error)");
  EXPECT_EQ(validateError([](Outer& o) { o.axis[2] = 3.0; }),
            "Outer: top.axis[2] = 3.0 is out of range [-1.0, 1.0]");
  EXPECT_EQ(validateError([](Outer& o) { o.weights[8] = std::nan(""); }),
            "Outer: top.deep.weights[8] = .nan is out of range [0.0, 1000.0]");
  EXPECT_EQ(validateError([](Outer& o) { o.inner.gain = -1.0; }),
            "Outer: top.inner.gain = -1.0 is out of range [0.0, 10.0]");
  EXPECT_EQ(validateError([](Outer& o) { o.delegate.offset[0] = 2.0; }),
            "Outer: top.delegate.offset[0] = 2.0 is out of range [-1.0, 1.0]");
  EXPECT_EQ(validateError([](Outer& o) { o.inner.mode = static_cast<Mode>(5); }),
            "Outer: top.inner.mode = 5 is not one of slow | fast");
  Inner in;
  in.offset[1] = -4.0;
  try {
    innerSchema().validate(in, "Inner", "top.inner.");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "Inner: top.inner.offset[1] = -4.0 is out of range [-1.0, 1.0]");
  }
}

TEST(Schema, DescribeListsNestedKeysWithDefaultsAndRanges) {
  const std::string d = outerSchema().describe(Outer());
  EXPECT_NE(d.find("top.axis "), std::string::npos) << d;
  EXPECT_NE(d.find("[0.0, 0.0, 1.0]"), std::string::npos) << d;
  EXPECT_NE(d.find("3 x [-1.0, 1.0]"), std::string::npos) << d;
  EXPECT_NE(d.find("top.deep.weights "), std::string::npos) << d;
  EXPECT_NE(d.find("top.inner.offset "), std::string::npos) << d;
  EXPECT_NE(d.find("top.delegate.mode "), std::string::npos) << d;
  EXPECT_NE(d.find("slow | fast"), std::string::npos) << d;
  EXPECT_NE(d.find("top.limit "), std::string::npos) << d;
  EXPECT_NE(d.find("none"), std::string::npos) << d;
  // one line per key, in the table's order
  EXPECT_LT(d.find("top.steps"), d.find("top.inner.gain"));
  EXPECT_LT(d.find("top.inner.gain"), d.find("top.delegate.gain"));
  EXPECT_EQ(std::count(d.begin(), d.end(), '\n'), 11);
}

}  // namespace
}  // namespace ommpc::config
