// Hostile input to the YAML reader: a second document, empty list entries, the "did you mean"
// hints, the cost of the duplicate-key check, FIFOs, node and size limits, huge scalars quoted
// short.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <ommpc/config/reader.hpp>
#include <ommpc/errors.hpp>
#include <string>

#include "support/hostile.hpp"

namespace ommpc::config {
namespace {

using test::contains;
using test::errorOf;

TEST(HostileYaml, ASecondDocumentIsAnError) {
  const std::string msg = errorOf([] { Reader::loadString("a: 1\n---\nb: 2\n", "two.yaml"); });
  EXPECT_TRUE(contains(msg, "two.yaml:2: a second YAML document")) << msg;
  EXPECT_EQ(errorOf([] { Reader::loadString("---\na: 1\n...\n", "one.yaml"); }), "");
  EXPECT_TRUE(contains(errorOf([] { Reader::loadString("a: 1\n...\nb: 2\n", "end.yaml"); }),
                       "end.yaml:3: a second YAML document"));
  EXPECT_EQ(errorOf([] { Reader::loadString("# c\n--- # first\na: '--- not a marker'\n", "m"); }),
            "");
  EXPECT_EQ(errorOf([] { Reader::loadString("# only a comment\n", "c.yaml"); }), "");
}

TEST(HostileYaml, AnAliasInsideItsOwnAnchorIsAnErrorNotACrash) {
  // the cycle made the document check recurse until the stack overflowed (a segfault)
  for (const char* text : {"a: &x [*x]\n", "a: &x {b: *x}\n", "a: &x [1, [2, *x]]\n"}) {
    const std::string msg = errorOf([&] { Reader::loadString(text, "cycle.yaml"); });
    EXPECT_TRUE(contains(msg, "cycle.yaml:")) << msg;
    EXPECT_TRUE(contains(msg, "nests deeper than 64 levels")) << msg;
  }
  // a deep but finite document is read
  std::string deep = "a: ";
  for (int i = 0; i < 30; ++i) deep += "[";
  for (int i = 0; i < 30; ++i) deep += "]";
  EXPECT_EQ(errorOf([&] { Reader::loadString(deep + "\n", "deep.yaml"); }), "");
}

TEST(HostileYaml, EmptyListEntriesAreErrors) {
  const Reader r = Reader::loadString("q: [1, 2, ]\nw: [1, , 3]\ne: ['a,]', 2]\n", "l.yaml");
  Eigen::VectorXd v;
  std::string msg = errorOf([&] { r.getVector("q", v, -1, -10.0, 10.0); });
  EXPECT_TRUE(contains(msg, "l.yaml:1: q: empty entry")) << msg;
  msg = errorOf([&] { r.getVector("w", v, -1, -10.0, 10.0); });
  EXPECT_TRUE(contains(msg, "l.yaml:2: w[1]: expected a number, got nothing")) << msg;
  msg = errorOf([&] { r.getVector("e", v, -1, -10.0, 10.0); });
  EXPECT_FALSE(contains(msg, "empty entry")) << msg;  // the comma is inside quotes
}

TEST(HostileYaml, DidYouMeanOnlySuggestsCloseKeys) {
  double d = 0.0;
  {  // 'kp' is not a typo of 'dt' (two edits in two letters)
    const Reader r = Reader::loadString("kp: 1\n", "k.yaml");
    r.get("dt", d, 0.0, 1.0);
    const std::string msg = errorOf([&] { r.finish(); });
    EXPECT_TRUE(contains(msg, "unknown key 'kp'")) << msg;
    EXPECT_FALSE(contains(msg, "did you mean")) << msg;
  }
  {  // case and one transposition are
    const Reader r = Reader::loadString("Horizon: 1\n", "h.yaml");
    r.get("horizon", d, 0.0, 10.0);
    EXPECT_TRUE(contains(errorOf([&] { r.finish(); }), "did you mean 'horizon'?"));
  }
}

TEST(HostileYaml, SectionsAskedForWithHasAreKnown) {
  // A loader that reads a section only when has() finds it: the typo 'simm' must still be
  // matched against 'sim' (and 'sim' listed as known) although there is no section 'sim'.
  const Reader r = Reader::loadString("simm:\n  seed: 1\n", "s.yaml");
  if (r.has("plant")) r.child("plant").finish();
  if (r.has("sim")) r.child("sim").finish();
  const std::string msg = errorOf([&] { r.finish(); });
  EXPECT_TRUE(
      contains(msg, "s.yaml:1: unknown key 'simm' (known: plant, sim; did you mean 'sim'?)"))
      << msg;
}

TEST(HostileYaml, AKeyAtTheWrongLevelNamesItsSection) {
  const Reader r = Reader::loadString("plant:\n  inertia: [1, 1, 1]\nmass: 2\n", "m.yaml");
  double m = 0.0;
  const Reader plant = r.child("plant");
  plant.get("mass", m, 0.0, 10.0);
  Eigen::Vector3d j;
  plant.get("inertia", j, 0.0, 10.0);
  const std::string msg = errorOf([&] { r.finish(); });
  EXPECT_TRUE(contains(msg, "m.yaml:3: unknown key 'mass'")) << msg;
  EXPECT_TRUE(contains(msg, "'mass' belongs in section 'plant'")) << msg;
}

// Linear, not quadratic: 4x the keys take about 4x the time (a quadratic check: 16x). A ratio of
// two back-to-back loads, not a wall-clock limit, so that a busy machine or a sanitizer build
// does not fail it; the best of three of each evens out the noise.
TEST(HostileYaml, TheDuplicateKeyCheckIsLinear) {
  const auto keys = [](int n) {
    std::string text;
    for (int i = 0; i < n; ++i) text += "k" + std::to_string(i) + ": 1\n";
    return text;
  };
  const auto seconds = [](const std::string& text) {
    double best = 1e9;
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      EXPECT_EQ(errorOf([&] { Reader::loadString(text, "big.yaml"); }), "");
      best = std::min(best,
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
  };
  std::string text = keys(160000);
  const double small = seconds(keys(40000)), large = seconds(text);
  EXPECT_LT(large, 8.0 * small) << "40000 keys: " << small << " s, 160000 keys: " << large
                                << " s (quadratic duplicate check?)";
  text += "k7: 2\n";
  EXPECT_TRUE(contains(errorOf([&] { Reader::loadString(text, "big.yaml"); }),
                       "big.yaml:160001: duplicate key 'k7' (first at line 8)"));
}

TEST(HostileYaml, FifosAndDirectoriesAreRefusedWithoutBlocking) {
  const test::HostileDir dir("yaml");
  const std::string f = dir.fifo("pipe.yaml");
  std::string msg = test::errorOfFifoRead(f, [&] { Reader::loadFile(f); });
  EXPECT_TRUE(contains(msg, "cannot read: is a FIFO")) << msg;
  msg = errorOf([&] { Reader::loadFile(dir.path("")); });
  EXPECT_TRUE(contains(msg, "is a directory")) << msg;
}

TEST(HostileYaml, NodeAndSizeLimitsAreNamed) {
  // "Billion laughs": each alias use counts, so the check stops long before 10^9 nodes.
  std::string text = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  std::string prev = "a";
  for (char c = 'b'; c <= 'j'; ++c) {
    text += std::string(1, c) + ": &" + c + " [";
    for (int i = 0; i < 10; ++i) text += (i ? ", *" : "*") + prev;
    text += "]\n";
    prev = std::string(1, c);
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::string msg = errorOf([&] { Reader::loadString(text, "laughs.yaml"); });
  EXPECT_TRUE(contains(msg, "ReaderLimits::maxNodes")) << msg;
  // a guard against expanding the 10^10 nodes, not a speed test: it stops after 10^6
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 60.0);
  ReaderLimits l;
  l.maxBytes = 8;
  msg = errorOf([&] { Reader::loadString("mass: 1.0\n", "s.yaml", l); });
  EXPECT_TRUE(contains(msg, "ReaderLimits::maxBytes")) << msg;
}

TEST(HostileYaml, HugeScalarsAreQuotedShort) {
  const Reader r = Reader::loadString("mass: " + std::string(1 << 20, 'x') + "\n", "h.yaml");
  double m = 0.0;
  const std::string msg = errorOf([&] { r.get("mass", m, 0.0, 1.0); });
  EXPECT_LT(msg.size(), 200u) << msg.substr(0, 200);
  EXPECT_TRUE(contains(msg, "expected a number, got \"" + std::string(40, 'x') + "\"…")) << msg;
}

}  // namespace
}  // namespace ommpc::config
