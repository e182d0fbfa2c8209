#pragma once
// Internal helpers shared by the closed loops of src/sim/ (not installed).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <utility>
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

/// Commands issued but possibly not yet acting: command i acts on [t_i + L, t_{i+1} + L).
/// predict() carries an estimate at time t over [t, t + L] with the model and the commands that
/// act in that interval — latency compensation with what the flight computer knows.
template <class Model>
class LatencyPredictor {
 public:
  using Point = typename Model::Point;
  using Input = typename Model::Input;
  LatencyPredictor(double latency, const Input& initial) : latency_(latency), initial_(initial) {}
  bool active() const { return latency_ > 0.0; }
  void issued(double t, const Input& u) { queue_.emplace_back(t, u); }
  Point predict(const Model& model, const Point& x, double t) {
    const double L = latency_;
    while (queue_.size() > 1 && queue_[1].first + L <= t + 1e-12) {
      initial_ = queue_.front().second;
      queue_.pop_front();
    }
    Point xh = x;
    double tau = t;
    while (tau < t + L - 1e-12) {
      const Input* u = &initial_;
      std::size_t next = 0;
      for (std::size_t i = 0; i < queue_.size(); ++i) {
        if (queue_[i].first + L <= tau + 1e-12) {
          u = &queue_[i].second;
          next = i + 1;
        }
      }
      double tEnd = t + L;
      if (next < queue_.size()) tEnd = std::min(tEnd, queue_[next].first + L);
      xh = model.manifold().oplus(xh, (tEnd - tau) * model.flow(xh, *u));
      tau = tEnd;
    }
    return xh;
  }

 private:
  double latency_;
  Input initial_;
  std::deque<std::pair<double, Input>> queue_;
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
