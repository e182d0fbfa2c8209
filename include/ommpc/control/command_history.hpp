#pragma once
/// \file
/// The commands a controller issued and the times they act, for latency compensation: command i,
/// issued at t_i, acts on [t_i + L, t_{i+1} + L) (before the first one, the initial command).
/// A fixed ring (no allocation after construction); the closed loops' estimate prediction and
/// the rate-loop MPC's lag observer walk it segment by segment.
#include <algorithm>
#include <array>
#include <string>

#include "ommpc/errors.hpp"

namespace ommpc::control {

template <class Input, int Capacity = 256>
class CommandHistory {
 public:
  static constexpr int kCapacity = Capacity;

  explicit CommandHistory(double latency = 0.0, const Input& initial = Input::Zero())
      : latency_(latency), initial_(initial) {}

  double latency() const { return latency_; }
  void setLatency(double seconds) { latency_ = seconds; }
  /// Forgets every command; `initial` acts until the first one issued.
  void reset(const Input& initial) {
    initial_ = initial;
    head_ = count_ = 0;
  }
  /// Records a command issued at t (times non-decreasing). ommpc::Error when Capacity commands
  /// are already waiting (dropBefore was not called).
  void push(double t, const Input& u) {
    if (count_ == Capacity)
      throw Error("command history: more than " + std::to_string(Capacity) +
                  " commands waiting for their latency");
    ring_[(head_ + count_) % Capacity] = Entry{t, u};
    ++count_;
  }
  /// The command acting at t.
  const Input& actingAt(double t) const {
    const Input* u = &initial_;
    for (int i = 0; i < count_ && at(i).t + latency_ <= t + 1e-12; ++i) u = &at(i).u;
    return *u;
  }
  /// Calls f(u, h) for each piece [τ, τ + h) of [t0, t1) over which one command u acts, in order.
  template <class F>
  void forEachSegment(double t0, double t1, F&& f) const {
    double tau = t0;
    while (tau < t1 - 1e-12) {
      const Input& u = actingAt(tau);
      double tEnd = t1;
      for (int i = 0; i < count_; ++i) {
        const double ti = at(i).t + latency_;
        if (ti > tau + 1e-12) {
          tEnd = std::min(tEnd, ti);
          break;
        }
      }
      f(u, tEnd - tau);
      tau = tEnd;
    }
  }
  /// Forgets the commands that stopped acting before t: the one acting at t becomes the initial.
  void dropBefore(double t) {
    while (count_ > 0 && at(0).t + latency_ <= t + 1e-12) {
      initial_ = at(0).u;
      head_ = (head_ + 1) % Capacity;
      --count_;
    }
  }

 private:
  struct Entry {
    double t = 0.0;
    Input u = Input::Zero();
  };
  const Entry& at(int i) const { return ring_[(head_ + i) % Capacity]; }
  double latency_;
  Input initial_;
  std::array<Entry, Capacity> ring_{};
  int head_ = 0, count_ = 0;
};

}  // namespace ommpc::control
