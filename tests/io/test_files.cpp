// Output files are complete or absent; helper programs run without a shell.
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include "ommpc/errors.hpp"
#include "ommpc/io/files.hpp"
#include "ommpc/io/process.hpp"

namespace fs = std::filesystem;
using namespace ommpc;

namespace {

fs::path freshDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("ommpc_io_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int entries(const fs::path& d) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}

// RLIMIT_FSIZE makes write(2) fail with EFBIG past `bytes` (SIGXFSZ ignored): a full disk as the
// process sees it, without root or a small file system.
struct FileSizeLimit {
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved);
    old = signal(SIGXFSZ, SIG_IGN);
    rlimit r = saved;
    r.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &r);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved);
    signal(SIGXFSZ, old);
  }
  rlimit saved{};
  void (*old)(int) = nullptr;
};

}  // namespace

TEST(WriteFileAtomic, WritesTheTextAndLeavesNoTemporary) {
  const fs::path d = freshDir("ok");
  const std::string text(100000, 'x');
  io::writeFileAtomic((d / "a.csv").string(), text);
  EXPECT_EQ(slurp(d / "a.csv"), text);
  io::writeFileAtomic((d / "a.csv").string(), "second");
  EXPECT_EQ(slurp(d / "a.csv"), "second");
  EXPECT_EQ(entries(d), 1);
  fs::remove_all(d);
}

TEST(WriteFileAtomic, ADiskFullKeepsTheOldFileAndSaysSo) {
  const fs::path d = freshDir("full");
  const std::string path = (d / "summary.json").string();
  io::writeFileAtomic(path, "{\"old\": true}\n");
  {
    FileSizeLimit limit(4096);
    try {
      io::writeFileAtomic(path, std::string(1 << 20, 'y'));
      FAIL() << "a write past the file-size limit passed";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("cannot write " + path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("too large"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(slurp(path), "{\"old\": true}\n");  // untouched, not cut
  EXPECT_EQ(entries(d), 1);                     // no temporary left behind
  fs::remove_all(d);
}

TEST(WriteFileAtomic, AMissingDirectoryIsAnIoError) {
  EXPECT_THROW(io::writeFileAtomic("/nonexistent-ommpc-dir/x.json", "{}"), IoError);
  // a regular file where the directory should be
  const fs::path d = freshDir("notdir");
  io::writeFileAtomic((d / "f").string(), "");
  EXPECT_THROW(io::writeFileAtomic((d / "f" / "x.json").string(), "{}"), IoError);
  EXPECT_THROW(io::ensureDirectory((d / "f").string()), IoError);
  EXPECT_THROW(io::ensureDirectory((d / "f" / "sub").string()), IoError);
  EXPECT_THROW(io::ensureDirectory(""), IoError);
  fs::remove_all(d);
}

TEST(RemoveStale, RemovesAFileAndIgnoresAnAbsentOne) {
  const fs::path d = freshDir("stale");
  io::writeFileAtomic((d / "summary.json").string(), "{}");
  io::removeStale((d / "summary.json").string());
  EXPECT_FALSE(fs::exists(d / "summary.json"));
  EXPECT_NO_THROW(io::removeStale((d / "summary.json").string()));
  fs::create_directories(d / "dir" / "x");
  EXPECT_THROW(io::removeStale((d / "dir").string()), IoError);  // not empty: not ours
  fs::remove_all(d);
}

TEST(SafeFileStem, NamesBecomeOneHarmlessComponent) {
  EXPECT_EQ(io::safeFileStem("helix-flips"), "helix-flips");
  EXPECT_EQ(io::safeFileStem("a/b/good.csv"), "good");
  EXPECT_EQ(io::safeFileStem("../../etc/passwd"), "passwd");
  EXPECT_EQ(io::safeFileStem("we\"ird\\x.csv"), "we_ird_x");
  EXPECT_EQ(io::safeFileStem("x';touch P;'"), "x__touch_P__");
  EXPECT_EQ(io::safeFileStem("hover@1.2"), "hover_1_2");  // a scale, not an extension
  EXPECT_EQ(io::safeFileStem("yard-loop.csv_on_hills"), "yard-loop_csv_on_hills");
  EXPECT_EQ(io::safeFileStem("run.h5"), "run");
  EXPECT_EQ(io::safeFileStem(".hidden"), "_hidden");
  EXPECT_EQ(io::safeFileStem(""), "unnamed");
  EXPECT_EQ(io::safeFileStem("/"), "unnamed");
  const std::regex ok("[A-Za-z0-9_-]{1,64}");
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    std::string s(rng() % 200, '\0');
    for (char& c : s) c = static_cast<char>(rng() % 256);
    const std::string stem = io::safeFileStem(s);
    EXPECT_TRUE(std::regex_match(stem, ok)) << stem;
  }
}

TEST(UniqueStems, EqualNamesGetDistinctStems) {
  io::UniqueStems u;
  EXPECT_EQ(u.take("good"), "good");
  EXPECT_EQ(u.take("good"), "good-2");
  EXPECT_EQ(u.take("good"), "good-3");
  EXPECT_EQ(u.take("good-2"), "good-2-2");
  EXPECT_EQ(u.take("other"), "other");
}

TEST(RunProcess, ArgumentsAreDataNotCommands) {
  const fs::path d = freshDir("spawn");
  const std::string hostile = (d / "x';touch P;'").string();
  const std::string hostile2 = (d / "$(touch Q)`touch R`").string();
  ASSERT_EQ(io::runProcess({"/usr/bin/touch", hostile, hostile2}), 0);
  EXPECT_TRUE(fs::exists(hostile));
  EXPECT_TRUE(fs::exists(hostile2));
  EXPECT_EQ(entries(d), 2);  // no P, Q or R anywhere in it
  EXPECT_FALSE(fs::exists("P"));
  EXPECT_FALSE(fs::exists("Q"));
  EXPECT_EQ(io::runProcess({"/bin/false"}), 1);
  EXPECT_THROW(io::runProcess({"/nonexistent/program"}), IoError);
  EXPECT_THROW(io::runProcess({"relative/program"}), IoError);
  EXPECT_THROW(io::runProcess({}), IoError);
  fs::remove_all(d);
}
