#pragma once
/// \file closed_loop.hpp
/// The generic closed loop: any System, a Plant of it, a Controller of it, a Reference and a
/// Metrics type; one runner with latency prediction, one log, one summary (docs/adding-a-robot.md).
///
///   sim::MpcController<MySystem> ctrl(model, settings);
///   MyPlant plant(...);  plant.reset(x0, u0);
///   const sim::LoopResult r = sim::runClosedLoop(model, plant, ctrl, reference, MyMetrics{},
///                                                {.period = 0.01, .duration = 10.0});
///   sim::writeLoopCsv(os, r);  const std::string json = sim::loopSummaryJson(r);
///
/// Each control period T: the true state is scored against the reference (Metrics::sample; a
/// non-empty Metrics::diverged ends the run), the controller gets the plant's estimate —
/// carried over the plant's latency L with the model and the commands in flight when latency
/// compensation is on — and the time t + L at which its command acts, and the plant advances T.
/// A DomainError from the controller's step or an ommpc::Error from the plant's advance ends
/// the run cleanly as diverged, with the error's message as the reason.
#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <concepts>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "ommpc/control/command_history.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/mpc/controller.hpp"
#include "ommpc/system/system.hpp"

namespace ommpc::sim {

/// What the closed loop needs of a simulated plant of system S.
template <class P, class S>
concept Plant = System<S> && requires(P& p, const P& cp, const typename S::State::Point& x,
                                      const typename S::Input& u, double dt) {
  p.reset(x, u);  ///< start at x with u applied
  p.command(u);   ///< the controller's command, issued now (acts after the latency)
  p.advance(dt);  ///< integrate the truth over dt
  { cp.trueState() } -> std::convertible_to<typename S::State::Point>;
  { p.estimate() } -> std::convertible_to<typename S::State::Point>;  ///< what is measured
  { cp.actualInput() } -> std::convertible_to<typename S::Input>;     ///< what acts now
  { cp.latency() } -> std::convertible_to<double>;                    ///< s, ≥ 0
};

/// A reference trajectory of system S: x^d(t), u^d(t), defined for every t ≥ 0 (the MPC's
/// window looks past duration(), the length of the run it was made for).
template <System S>
class Reference {
 public:
  using Point = typename S::State::Point;
  using Input = typename S::Input;
  virtual ~Reference() = default;
  virtual void sample(double t, Point& x, Input& u) const = 0;
  virtual double duration() const = 0;
  virtual std::string name() const = 0;
};

template <System S>
struct ControlOutput {
  typename S::Input u;
  bool solved = true;
  int iterations = 0;
  int status = 0;  ///< the controller's status code (OnManifoldMpc: qp::Status, 0 = Solved)
};

/// A controller of system S; the loop calls step once per control period.
template <System S>
class Controller {
 public:
  using Point = typename S::State::Point;
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  /// The command for state x (the estimate, carried over the latency) acting at time t.
  virtual ControlOutput<S> step(const Point& x, double t, const Reference<S>& ref) = 0;
};

/// OnManifoldMpc<S> as a Controller.
template <System S>
class MpcController final : public Controller<S> {
 public:
  using Point = typename S::State::Point;
  using Input = typename S::Input;
  MpcController(S model, const typename OnManifoldMpc<S>::Settings& settings)
      : mpc_(std::move(model), settings) {}
  std::string name() const override { return "ommpc"; }
  ControlOutput<S> step(const Point& x, double t, const Reference<S>& ref) override {
    const auto& r =
        mpc_.step(x, t, [&ref](double tk, Point& xk, Input& uk) { ref.sample(tk, xk, uk); });
    return {r.u, r.status == qp::Status::Solved, r.iterations, static_cast<int>(r.status)};
  }
  OnManifoldMpc<S>& mpc() { return mpc_; }

 private:
  OnManifoldMpc<S> mpc_;
};

/// Latency compensation with what the flight computer knows: predict() carries an estimate at
/// time t over [t, t + L] with the model and the commands that act in that interval (one Euler
/// step per command; control::CommandHistory says which acts when).
template <class Model>
class LatencyPredictor {
 public:
  using Point = typename Model::State::Point;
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

/// The scores of one robot kind: named numbers per sample (errors in the robot's own terms) and
/// the condition that ends a run. `out` has columns().size() entries.
template <class Mx, class S>
concept Metrics = System<S> &&
    requires(const Mx& m, double t, const typename S::State::Point& x, const typename S::Input& u,
             std::span<double> out, std::span<const double> row) {
  { m.columns() } -> std::convertible_to<std::vector<std::string>>;
  m.sample(t, x, x, u, u, out);  ///< (t, true state, reference, applied input, reference input)
  { m.diverged(row) } -> std::convertible_to<std::string>;  ///< empty while fine
};

struct LoopOptions {
  double period = 0.01;    ///< control period T, s
  double duration = 10.0;  ///< s
  bool latencyCompensation = true;
  std::function<void(double)> progress = {};  ///< fraction done, at most every 200 ms
};

/// A run: the log as named columns (t, the metrics, the state's and the reference's ambient
/// coordinates, the command and the reference input, step_us, iterations, status) and its
/// totals.
struct LoopResult {
  std::string robot, reference, controller, plant;
  std::vector<std::string> columns;
  std::vector<double> values;  ///< row-major, columns.size() per row
  std::vector<std::string> metricColumns;
  int solverFailures = 0;
  bool diverged = false;
  std::string divergeReason;
  double simTime = 0.0, wallTime = 0.0;
  /// Robot-specific summary entries (name, value), added by the caller after the run.
  std::vector<std::pair<std::string, double>> extra;

  std::size_t rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
  int column(const std::string& name) const;  ///< index, −1 if absent
  double at(std::size_t row, int col) const { return values[row * columns.size() + col]; }
  /// The values of one column (throws ConfigError naming it when absent).
  std::vector<double> series(const std::string& name) const;
  struct Stats {
    double mean = 0.0, median = 0.0, min = 0.0, max = 0.0;
    std::size_t n = 0;  ///< rows counted (0: all four are 0)
  };
  /// Mean, median (the upper one for an even count), min and max of one column over the rows
  /// with t ≥ fromTime (ConfigError naming the column when it is absent).
  Stats stats(const std::string& name, double fromTime = -1e300) const;
};

/// Ambient coordinate names of a manifold's point: "q0", "q1", "q2", "w0", ... (component names
/// of a product, `prefix` + index otherwise).
template <Manifold M>
std::vector<std::string> ambientColumns(const M& man, const std::string& prefix) {
  std::vector<std::string> names;
  if constexpr (requires { M::kCount; }) {
    detail::forIndex<M::kCount>([&](auto I) {
      using Mi = typename M::template Component<I>;
      const auto& mi = man.template component<I>();
      std::string base(detail::componentName<Mi>());
      if (base.empty()) base = "x" + std::to_string(I);
      const auto n = mi.ambient(mi.identity()).size();
      for (Eigen::Index i = 0; i < n; ++i) names.push_back(prefix + base + std::to_string(i));
    });
  } else {
    const auto n = man.ambient(man.identity()).size();
    for (Eigen::Index i = 0; i < n; ++i) names.push_back(prefix + "x" + std::to_string(i));
  }
  return names;
}

namespace detail {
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

/// Checks the options and returns the number of control steps (ConfigError on bad values).
int loopSteps(const LoopOptions& opt);
}  // namespace detail

/// Runs the loop from the plant's current state (reset it first); see the file comment.
template <System S, Plant<S> P, Metrics<S> Mx>
LoopResult runClosedLoop(const S& model, P& plant, Controller<S>& ctrl, const Reference<S>& ref,
                         const Mx& metrics, const LoopOptions& opt) {
  using Clock = std::chrono::steady_clock;
  using Point = typename S::State::Point;
  using Input = typename S::Input;
  const auto wall0 = Clock::now();
  const int steps = detail::loopSteps(opt);
  const auto& M = model.manifold();
  const double latency = plant.latency();
  if (!(std::isfinite(latency) && latency >= 0.0))
    throw ConfigError("runClosedLoop: the plant's latency must be finite and >= 0");
  const bool compensate = opt.latencyCompensation && latency > 0.0;
  LatencyPredictor<S> predictor(latency, plant.actualInput());

  LoopResult res;
  res.reference = ref.name();
  res.controller = ctrl.name();
  res.metricColumns = metrics.columns();
  res.columns = {"t"};
  res.columns.insert(res.columns.end(), res.metricColumns.begin(), res.metricColumns.end());
  for (const auto& c : ambientColumns(M, "")) res.columns.push_back(c);
  for (const auto& c : ambientColumns(M, "ref_")) res.columns.push_back(c);
  for (int j = 0; j < S::kInputDim; ++j) res.columns.push_back("u" + std::to_string(j));
  for (int j = 0; j < S::kInputDim; ++j) res.columns.push_back("ref_u" + std::to_string(j));
  res.columns.push_back("step_us");
  res.columns.push_back("iterations");
  res.columns.push_back("status");
  const std::size_t width = res.columns.size(), nm = res.metricColumns.size();
  res.values.reserve(width * static_cast<std::size_t>(steps));
  std::vector<double> row(width);

  Point xr = M.identity();
  Input ur = Input::Zero();
  detail::ProgressThrottle tick(opt.progress);
  for (int k = 0; k < steps; ++k) {
    const double t = k * opt.period;
    const Point xt = plant.trueState();
    const Input ua = plant.actualInput();
    ref.sample(t, xr, ur);
    row[0] = t;
    metrics.sample(t, xt, xr, ua, ur, std::span<double>(row.data() + 1, nm));
    if (std::string why = metrics.diverged(std::span<const double>(row.data() + 1, nm));
        !why.empty()) {
      res.diverged = true;
      res.divergeReason = why + " at t = " + std::to_string(t) + " s";
      break;
    }
    const auto c0 = Clock::now();
    ControlOutput<S> out;
    try {
      Point xh = plant.estimate();
      if (compensate) xh = predictor.predict(model, xh, t);
      out = ctrl.step(xh, t + (compensate ? latency : 0.0), ref);
    } catch (const DomainError& e) {  // e.g. a vehicle at the edge of its surface
      res.diverged = true;
      res.divergeReason = std::string("left the domain: ") + e.what();
      break;
    }
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - c0).count();
    if (!out.solved) ++res.solverFailures;
    plant.command(out.u);
    if (compensate) predictor.issued(t, out.u);

    std::size_t c = 1 + nm;
    const auto ax = M.ambient(xt), ar = M.ambient(xr);
    for (Eigen::Index i = 0; i < ax.size(); ++i) row[c++] = ax[i];
    for (Eigen::Index i = 0; i < ar.size(); ++i) row[c++] = ar[i];
    for (int j = 0; j < S::kInputDim; ++j) row[c++] = out.u[j];
    for (int j = 0; j < S::kInputDim; ++j) row[c++] = ur[j];
    row[c++] = us;
    row[c++] = out.iterations;
    row[c++] = out.status;
    res.values.insert(res.values.end(), row.begin(), row.end());

    try {
      plant.advance(opt.period);
    } catch (const Error& e) {  // the plant cannot go on (left its domain, non-finite state)
      res.diverged = true;
      res.divergeReason = e.what();
      break;
    }
    res.simTime = (k + 1) * opt.period;
    tick(static_cast<double>(k + 1) / steps);
  }
  tick.done();
  res.wallTime = std::chrono::duration<double>(Clock::now() - wall0).count();
  return res;
}

/// The log as CSV: a header of the column names, one row per control step.
void writeLoopCsv(std::ostream& os, const LoopResult& r);
/// The summary as JSON: robot, reference, controller, plant; <metric>_mean and <metric>_max per
/// metric column; step_us_median/p99/max, solver_failures, diverged, diverge_reason, sim_time_s,
/// wall_time_s, steps; then the extra entries.
std::string loopSummaryJson(const LoopResult& r);

}  // namespace ommpc::sim
