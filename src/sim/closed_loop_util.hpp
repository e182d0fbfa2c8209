#pragma once
// Internal helpers shared by the closed loops of src/sim/ (not installed).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "ommpc/control/command_history.hpp"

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

/// Latency compensation with what the flight computer knows: predict() carries an estimate at
/// time t over [t, t + L] with the model and the commands that act in that interval (one Euler
/// step per command; control::CommandHistory says which acts when).
template <class Model>
class LatencyPredictor {
 public:
  using Point = typename Model::Point;
  using Input = typename Model::Input;
  LatencyPredictor(double latency, const Input& initial) : history_(latency, initial) {}
  bool active() const { return history_.latency() > 0.0; }
  void issued(double t, const Input& u) { history_.push(t, u); }
  Point predict(const Model& model, const Point& x, double t) {
    history_.dropBefore(t);
    Point xh = x;
    history_.forEachSegment(t, t + history_.latency(), [&](const Input& u, double h) {
      xh = model.manifold().oplus(xh, h * model.flow(xh, u));
    });
    return xh;
  }

 private:
  control::CommandHistory<Input> history_;
};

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
