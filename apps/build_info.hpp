#pragma once
// What `ommpc --version` says about the build: the version, the commit and the build type. The
// commit and build type come from build_info.cpp, generated at every build by
// apps/build_info.cmake (rewritten only when they change, so that nothing else rebuilds).
#include <string>

#include "ommpc/version.hpp"

namespace ommpc::app {

extern const char* const kBuildCommit;  ///< "1a2b3c4", "1a2b3c4-dirty", or "unknown"
extern const char* const kBuildType;    ///< CMake's build type: "Release", "Debug", ... or "none"

/// "0.1.0 (1a2b3c4, Release)"
inline std::string versionLine() {
  return std::string(kVersionString) + " (" + kBuildCommit + ", " + kBuildType + ")";
}

}  // namespace ommpc::app
