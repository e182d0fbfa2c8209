#pragma once
// Internal helpers shared by the closed loops of src/sim/ (not installed).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "ommpc/sim/closed_loop.hpp"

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

/// The generic loop's latency predictor (ommpc/sim/closed_loop.hpp).
template <class Model>
using LatencyPredictor = sim::LatencyPredictor<Model>;

/// Calls progress(fraction) at most every 200 ms.
class ProgressThrottle {
 public:
  explicit ProgressThrottle(const std::function<void(double)>& f) : f_(f) {}
  void operator()(double fraction) {
    if (!f_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ > std::chrono::milliseconds(200)) {
      f_(fraction);
      last_ = now;
    }
  }
  void done() {
    if (f_) f_(1.0);
  }

 private:
  const std::function<void(double)>& f_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace ommpc::sim::detail
