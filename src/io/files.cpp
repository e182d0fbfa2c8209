#include "ommpc/io/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "ommpc/errors.hpp"

namespace ommpc::io {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& path, int err) {
  throw IoError("cannot " + what + " " + path + ": " + std::strerror(err));
}

// write(2) until everything is written; false with errno set on failure.
bool writeAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

void writeFileAtomic(const std::string& path, const std::string& text) {
  const fs::path p(path);
  const std::string dir = p.has_parent_path() ? p.parent_path().string() : ".";
  std::string tmp = dir + "/." + p.filename().string() + ".tmp-XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) fail("write", path, errno);
  const auto abandon = [&](int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    fail("write", path, err);
  };
  if (!writeAll(fd, text.data(), text.size())) abandon(errno);
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) abandon(errno);
  // mkstemp creates the file 0600; outputs are ordinary files (0666 less the umask)
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd, 0666 & ~mask) != 0) abandon(errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail("write", path, err);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail("write", path, err);
  }
}

void ensureDirectory(const std::string& dir) {
  if (dir.empty()) throw IoError("the output directory name is empty");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create the output directory " + dir + ": " + ec.message());
  if (!fs::is_directory(dir, ec))
    throw IoError("the output directory " + dir + " exists and is not a directory");
}

void removeStale(const std::string& path) {
  std::error_code ec;
  fs::remove(path, ec);
  if (ec) throw IoError("cannot remove the stale output " + path + ": " + ec.message());
}

std::string safeFileStem(const std::string& name) {
  std::string last = name;
  while (!last.empty() && last.back() == '/') last.pop_back();
  const auto slash = last.find_last_of('/');
  if (slash != std::string::npos) last = last.substr(slash + 1);
  // A file extension (".csv", ".yaml", ".h5": up to 5 letters and digits, one letter at least)
  // goes; anything else after the last dot is part of the name ("hover@1.2" keeps its scale).
  const auto dot = last.find_last_of('.');
  if (dot != std::string::npos && dot > 0) {
    const std::string ext = last.substr(dot + 1);
    const auto alnum = [](unsigned char c) { return std::isalnum(c) != 0; };
    const auto alpha = [](unsigned char c) { return std::isalpha(c) != 0; };
    if (!ext.empty() && ext.size() <= 5 && std::all_of(ext.begin(), ext.end(), alnum) &&
        std::any_of(ext.begin(), ext.end(), alpha))
      last = last.substr(0, dot);
  }
  std::string out;
  for (const char ch : last) {
    if (out.size() == 64) break;
    const auto u = static_cast<unsigned char>(ch);
    const bool ok = (u >= '0' && u <= '9') || (u >= 'a' && u <= 'z') || (u >= 'A' && u <= 'Z') ||
                    ch == '-' || ch == '_';
    out += ok ? ch : '_';
  }
  return out.empty() ? "unnamed" : out;
}

std::string UniqueStems::take(const std::string& stem) {
  std::string s = stem;
  for (int k = 2; used_.count(s) != 0; ++k) s = stem + "-" + std::to_string(k);
  used_.insert(s);
  return s;
}

}  // namespace ommpc::io
