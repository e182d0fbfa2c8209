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
/// Each sample period T_s (LoopOptions::samplePeriod, the control period T by default): the true
/// state is scored against the reference (Metrics::sample; a non-empty Metrics::diverged ends
/// the run); then every control call due in [t, t + T_s) — one per period T, the plant advanced
/// to each — gets the plant's estimate, carried over the plant's latency L with the model and
/// the commands in flight when latency compensation is on, and the time t + L at which its
/// command acts (a controller that compensates the latency itself gets the estimate and t, see
/// Controller::compensatesLatency); the plant then advances to t + T_s and the sample is logged.
/// An ommpc::Error from the controller's step or the plant's advance ends the run cleanly as
/// diverged, with the error's message as the reason. The runner calls the controller's reset()
/// before the first step (a warm start set beforehand is forgotten).
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <concepts>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "ommpc/control/command_history.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/mpc/controller.hpp"
#include "ommpc/sim/run_totals.hpp"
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

/// Optional Plant hook: the command the actuators use now (after the latency). The latency
/// predictor starts from it; a plant without it starts the predictor from actualInput().
template <class P, class S>
concept PlantWithAppliedCommand = requires(const P& cp) {
  { cp.appliedCommand() } -> std::convertible_to<typename S::Input>;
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
  std::string failure = {};  ///< why, when !solved (empty: the status says it)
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
  /// Forget internal state (warm starts, plans) before a run; runClosedLoop calls it first.
  virtual void reset() {}
  /// A controller whose prediction model has states only it knows (an inner loop's lags)
  /// predicts its own estimate over the latency: it returns true, runClosedLoop calls
  /// setCommandLatency(L) (0 without compensation) before the run and hands it the estimate at
  /// the measurement time t, not predicted and not shifted by L.
  virtual bool compensatesLatency() const { return false; }
  virtual void setCommandLatency(double /*seconds*/) {}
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
  void reset() override { mpc_.reset(); }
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
  /// Metrics and log rows every samplePeriod seconds (0: every control period); the controller
  /// keeps its own period T (several calls per sample when T < samplePeriod).
  double samplePeriod = 0.0;
  bool latencyCompensation = true;
  /// Input-rate limits per input, |Δu_i| / Δt (absent or infinite entries: none), checked over
  /// consecutive commands: LoopResult::rateLimitRatio.
  std::vector<double> inputRateLimit = {};
  std::function<void(double)> progress = {};  ///< fraction done, at most every 200 ms
  /// Called with the row's index after each log row, outside the timed step (e.g. to record a
  /// controller's plan with the row).
  std::function<void(std::size_t)> afterRow = {};
};

/// A run: the log as named columns (t, the metrics, the state's and the reference's ambient
/// coordinates, the command and the reference input, step_us, iterations, status) and its
/// totals.
struct LoopResult : RunTotals {
  std::string robot, reference, controller, plant;
  std::vector<std::string> columns;
  std::vector<double> values;  ///< row-major, columns.size() per row
  std::vector<std::string> metricColumns;
  std::vector<double> stepUs;  ///< the time of every controller call, µs (RunTotals: its median …)
  /// The largest |Δu_i| / (limit_i · Δt) over consecutive commands (LoopOptions::inputRateLimit):
  /// ≤ 1 when the limits held, 0 without limits.
  double rateLimitRatio = 0.0;
  /// The metrics of the state the run ended in when no error stopped it: the true state after
  /// the last period, or the sample that diverged (neither is a log row). Empty when the
  /// controller or the plant threw.
  std::vector<double> endMetrics;
  /// Robot-specific summary entries (name, value), added by the caller after the run.
  std::vector<std::pair<std::string, double>> extra;

  std::size_t rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
  int column(const std::string& name) const;   ///< index, −1 if absent
  int require(const std::string& name) const;  ///< index (ConfigError naming it when absent)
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
    ::ommpc::detail::forIndex<M::kCount>([&](auto I) {
      using Mi = typename M::template Component<I>;
      const auto& mi = man.template component<I>();
      std::string base(::ommpc::detail::componentName<Mi>());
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

/// Checks the options and returns the number of samples (ConfigError on bad values, and on
/// more than kMaxRunSteps samples or 100 kMaxRunSteps controller calls).
int loopSteps(const LoopOptions& opt);
/// Fills the step-time statistics of r from r.stepUs.
void stepTimes(LoopResult& r);
/// "t = <t> s: <why>".
std::string failureText(double t, const std::string& why);
/// "<why> at t = <t> s".
std::string atTime(const std::string& why, double t);
}  // namespace detail

/// Runs the loop from the plant's current state (reset it first); see the file comment.
template <System S, Plant<S> P, Metrics<S> Mx>
LoopResult runClosedLoop(const S& model, P& plant, Controller<S>& ctrl, const Reference<S>& ref,
                         const Mx& metrics, const LoopOptions& opt) {
  using Clock = std::chrono::steady_clock;
  using Point = typename S::State::Point;
  using Input = typename S::Input;
  const auto wall0 = Clock::now();
  const int samples = detail::loopSteps(opt);
  const double Ts = opt.samplePeriod > 0.0 ? opt.samplePeriod : opt.period, Tc = opt.period;
  const auto& M = model.manifold();
  const double latency = plant.latency();
  if (!(std::isfinite(latency) && latency >= 0.0))
    throw ConfigError("runClosedLoop: the plant's latency must be finite and >= 0");
  const bool compensate = opt.latencyCompensation && latency > 0.0;
  ctrl.reset();
  const bool own = ctrl.compensatesLatency();  // predicts its own state over the latency
  if (own) ctrl.setCommandLatency(compensate ? latency : 0.0);
  const bool predict = compensate && !own;
  Input u0;
  if constexpr (PlantWithAppliedCommand<P, S>)
    u0 = plant.appliedCommand();
  else
    u0 = plant.actualInput();
  LatencyPredictor<S> predictor(latency, u0);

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
  res.values.reserve(width * static_cast<std::size_t>(samples));
  res.stepUs.reserve(static_cast<std::size_t>(std::min(samples * (Ts / Tc) + 2, 1e7)));
  std::vector<double> row(width);
  const auto sampleMetrics = [&](double t, const Point& xt, Point& xr, Input& ur) {
    ref.sample(t, xr, ur);
    metrics.sample(t, xt, xr, plant.actualInput(), ur, std::span<double>(row.data() + 1, nm));
  };
  std::vector<double> rateLimit(S::kInputDim, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < opt.inputRateLimit.size() && i < rateLimit.size(); ++i)
    rateLimit[i] = opt.inputRateLimit[i];

  Point xr = M.identity();
  Input ur = Input::Zero();
  ControlOutput<S> out;
  out.u = u0;
  double lastUs = 0.0, tPlant = 0.0, lastCommandTime = 0.0;
  long long calls = 0;
  detail::ProgressThrottle tick(opt.progress);
  bool threw = false, stepping = false;
  for (int k = 0; k < samples; ++k) {
    const double t = k * Ts, tEnd = (k + 1) * Ts;
    const Point xt = plant.trueState();
    row[0] = t;
    sampleMetrics(t, xt, xr, ur);
    if (std::string why = metrics.diverged(std::span<const double>(row.data() + 1, nm));
        !why.empty()) {
      res.diverged = true;
      res.divergeReason = detail::atTime(why, t);
      res.endMetrics.assign(row.begin() + 1, row.begin() + 1 + static_cast<std::ptrdiff_t>(nm));
      break;
    }
    try {
      for (double tc = calls * Tc; tc < tEnd - 1e-12; tc = calls * Tc) {
        if (tc > tPlant + 1e-12) {
          plant.advance(tc - tPlant);
          tPlant += tc - tPlant;
        }
        const auto c0 = Clock::now();
        stepping = true;
        Point xh = plant.estimate();
        if (predict) xh = predictor.predict(model, xh, tc);
        const Input uPrev = out.u;
        out = ctrl.step(xh, tc + (predict ? latency : 0.0), ref);
        stepping = false;
        lastUs = std::chrono::duration<double, std::micro>(Clock::now() - c0).count();
        res.stepUs.push_back(lastUs);
        if (!out.solved && res.solverFailures++ == 0)
          res.firstFailure = detail::failureText(
              tc, out.failure.empty() ? "status " + std::to_string(out.status) : out.failure);
        if (calls > 0 && tc > lastCommandTime)
          for (int i = 0; i < S::kInputDim; ++i)
            if (std::isfinite(rateLimit[i]))
              res.rateLimitRatio =
                  std::max(res.rateLimitRatio,
                           std::abs(out.u[i] - uPrev[i]) / (rateLimit[i] * (tc - lastCommandTime)));
        lastCommandTime = tc;
        plant.command(out.u);
        if (predict) predictor.issued(tc, out.u);
        ++calls;
      }
      if (tEnd > tPlant + 1e-12) {
        plant.advance(tEnd - tPlant);
        tPlant += tEnd - tPlant;
      }
    } catch (const Error& e) {
      // The controller (e.g. a vehicle's prediction at the edge of its surface) or the plant
      // (left its envelope, non-finite state) cannot go on; the sample's row is still logged,
      // with status -1 when the controller's step threw.
      res.diverged = threw = true;
      const bool domain = dynamic_cast<const DomainError*>(&e) != nullptr;
      res.divergeReason = (stepping && domain ? "left the domain: " : "") + std::string(e.what());
      if (stepping) out.status = -1;
    }

    std::size_t c = 1 + nm;
    const auto ax = M.ambient(xt), ar = M.ambient(xr);
    for (Eigen::Index i = 0; i < ax.size(); ++i) row[c++] = ax[i];
    for (Eigen::Index i = 0; i < ar.size(); ++i) row[c++] = ar[i];
    for (int j = 0; j < S::kInputDim; ++j) row[c++] = out.u[j];
    for (int j = 0; j < S::kInputDim; ++j) row[c++] = ur[j];
    row[c++] = lastUs;
    row[c++] = out.iterations;
    row[c++] = out.status;
    res.values.insert(res.values.end(), row.begin(), row.end());
    if (opt.afterRow) opt.afterRow(res.rows() - 1);
    if (threw) break;
    res.simTime = tEnd;
    tick(static_cast<double>(k + 1) / samples);
  }
  if (!res.diverged) {
    sampleMetrics(res.simTime, plant.trueState(), xr, ur);
    res.endMetrics.assign(row.begin() + 1, row.begin() + 1 + static_cast<std::ptrdiff_t>(nm));
  }
  tick.done();
  detail::stepTimes(res);
  res.wallTime = std::chrono::duration<double>(Clock::now() - wall0).count();
  return res;
}

/// The log as CSV: a header of the column names, one row per sample.
void writeLoopCsv(std::ostream& os, const LoopResult& r);
/// The summary as JSON: robot, reference, controller, plant; <metric>_mean and <metric>_max per
/// metric column; steps; step_us_median/p99/max, solver_failures, diverged, diverge_reason,
/// sim_time_s, wall_time_s; then the extra entries.
std::string loopSummaryJson(const LoopResult& r);

}  // namespace ommpc::sim
