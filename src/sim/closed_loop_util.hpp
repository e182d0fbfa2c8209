#pragma once
// Internal helpers shared by the closed loops of src/sim/ (not installed).
#include <algorithm>
#include <vector>

namespace ommpc::sim::detail {

/// Linear-interpolated percentile p ∈ [0, 1] of a sample (copied).
inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v.back();
}

}  // namespace ommpc::sim::detail
