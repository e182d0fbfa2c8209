#pragma once
// Helpers of the replay's JSON writers: rounded numbers (the page needs no more digits, and the
// file gets several times smaller), flat arrays.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>

namespace ommpc::app::replay::detail {

/// x rounded to `scale`ths (1e4: 0.1 mm); NaN stays NaN (written as null).
inline double rounded(double x, double scale) {
  return std::isfinite(x) ? std::round(x * scale) / scale : x;
}
inline void push3(nlohmann::json& a, const Eigen::Vector3d& v, double scale) {
  for (int i = 0; i < 3; ++i) a.push_back(rounded(v[i], scale));
}
/// Quaternion as x, y, z, w (three.js's order), normalized, rounded to 1e-6.
inline void pushQuat(nlohmann::json& a, const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond n = q.normalized();
  a.push_back(rounded(n.x(), 1e6));
  a.push_back(rounded(n.y(), 1e6));
  a.push_back(rounded(n.z(), 1e6));
  a.push_back(rounded(n.w(), 1e6));
}
/// The JSON text (invalid UTF-8 in names replaced, not thrown on).
inline std::string dumpJson(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace ommpc::app::replay::detail
