#pragma once
// The 3-D replay page of `--replay` (docs/replay.md): one self-contained HTML file, the run's data
// as JSON in <script type="application/json" id="ommpc-data">, the viewer (web/src/replay.js with
// three.js, bundled at build time) embedded in the binary.
#include <cstddef>
#include <string>
#include <vector>

#include "ommpc/manifold/surface.hpp"
#include "ommpc/sim/quadrotor_scenario.hpp"
#include "ommpc/sim/ugv_scenario.hpp"

namespace ommpc::app::replay {

/// At most this many frames per vehicle go into a page (longer logs are decimated).
inline constexpr std::size_t kMaxFrames = 5000;

/// True when the viewer was bundled into this binary (node and web/node_modules at build time).
bool bundleAvailable();
/// Throws ommpc::Error naming scripts/setup.sh when the viewer is not in this binary.
void requireBundle();

/// The log rows a page shows: all of them up to maxFrames, otherwise maxFrames rows evenly
/// spaced, round(k (rows − 1) / (maxFrames − 1)), k = 0..maxFrames − 1 (first and last kept).
std::vector<std::size_t> frameIndices(std::size_t rows, std::size_t maxFrames = kMaxFrames);
/// JSON text made safe inside a <script> element: "</" becomes "<\/" and "<!--" "\u003c!--"
/// (both still the same JSON).
std::string scriptSafe(const std::string& json);
/// Text for HTML element content: & < > " escaped.
std::string htmlEscape(const std::string& text);
/// The page: `title`, the JSON data text, the viewer.
std::string page(const std::string& title, const std::string& dataJson);

/// One flight of the quadrotor (sim::QuadrotorLogRow::predicted filled with
/// QuadrotorSimConfig::logPrediction for the horizon).
struct QuadrotorRun {
  std::string controller;
  const std::vector<sim::QuadrotorLogRow>* log = nullptr;
};
struct QuadrotorInfo {
  std::string trajectory, plant;
  double controlRate = 0;  ///< Hz, 0: not shown
  double thrustMin = 0, thrustMax = 0, rateMax = 0, gravity = 9.81;
};
/// The page of one trajectory: every run's vehicle in one scene, the reference of the longest.
std::string quadrotorPage(const QuadrotorInfo& info, const std::vector<QuadrotorRun>& runs);
/// Its JSON data (for tests).
std::string quadrotorData(const QuadrotorInfo& info, const std::vector<QuadrotorRun>& runs);

struct UgvInfo {
  std::string path, surface, plant;
  double speedMin = 0, speedMax = 0, yawRateMax = 0;
};
/// The ground vehicle's page: the surface around the path as a mesh, the vehicle oriented by
/// its yaw on the surface's tangent plane.
std::string ugvPage(const UgvInfo& info, const std::vector<sim::UgvLogRow>& log,
                    const SurfaceFunction& surface);

}  // namespace ommpc::app::replay
