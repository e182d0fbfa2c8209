#pragma once
// Helpers for the hostile-input tests: temporary files, a FIFO guard (so that a reader that
// blocks on a FIFO fails the test instead of hanging it), and message checks.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <string>

#include "ommpc/errors.hpp"

namespace ommpc::test {

class HostileDir {
 public:
  explicit HostileDir(const std::string& tag)
      : dir_(std::filesystem::temp_directory_path() /
             ("ommpc_hostile_" + tag + "_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir_);
  }
  ~HostileDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  std::string fifo(const std::string& name) const {
    const std::string p = (dir_ / name).string();
    ::mkfifo(p.c_str(), 0600);
    return p;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  std::filesystem::path dir_;
};

/// The message of the ommpc::Error `f` throws ("" if none; "other exception: …" for others).
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ommpc::Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("other exception: ") + e.what();
  }
  return "";
}

/// errorOf for a reader given a FIFO: if it has not returned after 3 s (it blocks in open()),
/// a writer opens and closes the FIFO to release it, and the result says "BLOCKED".
inline std::string errorOfFifoRead(const std::string& fifo, const std::function<void()>& f) {
  auto fut = std::async(std::launch::async, [&] { return errorOf(f); });
  if (fut.wait_for(std::chrono::seconds(3)) == std::future_status::ready) return fut.get();
  const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
  if (fd >= 0) ::close(fd);
  fut.wait();
  return "BLOCKED on the FIFO: " + fut.get();
}

inline bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace ommpc::test
