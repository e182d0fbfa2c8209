#pragma once
// Shared by the libFuzzer targets (fuzz/README.md): an input is either handed to a loader's
// in-memory overload or written to a per-process temporary file for loaders that take a path.
// ommpc::Error is the expected outcome of a hostile input; any other exception escapes (and
// aborts: a finding), as do crashes, sanitizer reports, timeouts and memory beyond -rss_limit_mb.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "ommpc/errors.hpp"

namespace ommpc_fuzz {

inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Writes the input to $TMPDIR/ommpc_fuzz_<pid><ext> (the same file for every run of a process).
inline const std::string& writeTemp(const std::uint8_t* data, std::size_t size, const char* ext) {
  static const std::string path = [ext] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/ommpc_fuzz_" +
           std::to_string(static_cast<long>(::getpid())) + ext;
  }();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

template <class F>
int expectOnlyOmmpcErrors(F&& f) {
  try {
    f();
  } catch (const ommpc::Error&) {
  }
  return 0;
}

}  // namespace ommpc_fuzz
