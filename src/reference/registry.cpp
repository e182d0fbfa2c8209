#include "ommpc/reference/registry.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "../util/text.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/library.hpp"
#include "ommpc/reference/min_snap.hpp"
#include "ommpc/reference/trajectory_file.hpp"

namespace ommpc::reference {

std::vector<std::string> trajectoryNames() {
  std::vector<std::string> names = libraryNames();
  const auto at = std::min<std::size_t>(3, names.size());
  names.insert(names.begin() + static_cast<std::ptrdiff_t>(at), "min-snap");
  return names;
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

TrajectoryPtr makeTrajectory(const std::string& name, const TrajectoryOptions& options) {
  if (name == "min-snap") {
    if (!options.waypointFile.empty()) return readMinSnapFile(options.waypointFile);
    return makeMinSnap();
  }
  const std::vector<std::string> lib = libraryNames();
  if (std::find(lib.begin(), lib.end(), name) != lib.end()) return makeLibraryTrajectory(name);
  std::error_code ec;  // a name the system refuses (e.g. too long) is not a file, not an exception
  if (std::filesystem::is_regular_file(name, ec)) {
    TrajectoryFileOptions fo;
    fo.vehicle = options.vehicle;
    return readTrajectoryFile(name, fo);
  }
  throw ConfigError("unknown trajectory '" + name + "': not a file, and not one of " +
                    joinNames(trajectoryNames()) +
                    ommpc::detail::didYouMean(name, trajectoryNames()));
}

}  // namespace ommpc::reference
