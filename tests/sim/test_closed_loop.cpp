// The generic closed loop (sim/closed_loop.hpp) on a scalar integrator ẋ = u with stub
// controllers and a plant whose every call is recorded: the multi-rate schedule, the latency
// handling of both kinds of controller, the input-rate ratio, the first failure and the metrics
// of the state the run ended in.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "ommpc/errors.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/sim/closed_loop.hpp"

namespace {

using namespace ommpc;

struct Integrator {
  using State = R1;
  using Input = Eigen::Matrix<double, 1, 1>;
  static constexpr int kInputDim = 1;
  State M;
  const State& manifold() const { return M; }
  State::Flow flow(const State::Point&, const Input& u) const { return u; }
};
using Point = Integrator::State::Point;
using Input = Integrator::Input;

Point pt(double x) {
  return Point::Constant(x);
}
Input in(double u) {
  return Input::Constant(u);
}

/// ẋ = the command issued `latency` seconds ago, integrated exactly; throws past `failAt`.
struct RecordingPlant {
  double latency_ = 0.0, t = 0.0, x = 0.0, failAt = 1e300;
  std::vector<std::pair<double, double>> commands;  // (issue time, u)
  std::vector<double> advances;
  double u0 = 0.0;
  void reset(const Point& x0, const Input& u) {
    x = x0[0];
    u0 = u[0];
    t = 0.0;
  }
  void command(const Input& u) { commands.emplace_back(t, u[0]); }
  double applied(double at) const {
    double u = u0;
    for (const auto& [ti, ui] : commands)
      if (ti + latency_ <= at + 1e-12) u = ui;
    return u;
  }
  void advance(double dt) {
    advances.push_back(dt);
    const int n = 100;
    for (int i = 0; i < n; ++i) x += dt / n * applied(t + (i + 0.5) * dt / n);
    t += dt;
    if (t > failAt) throw DomainError("the plant left its envelope");  // no prefix: not the step
  }
  Point trueState() const { return pt(x); }
  Point estimate() { return pt(x); }
  Input actualInput() const { return in(applied(t)); }
  double latency() const { return latency_; }
};
static_assert(sim::Plant<RecordingPlant, Integrator>);

/// The same plant with the optional hook: the command it applies now.
struct HookedPlant : RecordingPlant {
  Input appliedCommand() const { return in(applied(t)); }
  Input actualInput() const { return in(7.0); }  // a measurement that is not the command
};
static_assert(sim::PlantWithAppliedCommand<HookedPlant, Integrator>);

struct Zero final : sim::Reference<Integrator> {
  void sample(double, Point& x, Input& u) const override {
    x = pt(0.0);
    u = in(0.0);
  }
  double duration() const override { return 1.0; }
  std::string name() const override { return "zero"; }
};

/// Records what it is given; the command is a function of the call index.
struct Stub final : sim::Controller<Integrator> {
  bool own = false;
  double latencySet = -1.0;
  int resets = 0;
  std::vector<double> times, states;
  std::function<double(std::size_t)> law = [](std::size_t) { return 1.0; };
  std::function<bool(std::size_t)> fails = [](std::size_t) { return false; };
  std::size_t throwAt = 1u << 30;
  std::string name() const override { return "stub"; }
  sim::ControlOutput<Integrator> step(const Point& x, double t,
                                      const sim::Reference<Integrator>&) override {
    const std::size_t k = times.size();
    if (k == throwAt) throw DomainError("outside the map");
    times.push_back(t);
    states.push_back(x[0]);
    sim::ControlOutput<Integrator> o;
    o.u = in(law(k));
    o.solved = !fails(k);
    if (!o.solved) o.failure = "no solution";
    return o;
  }
  void reset() override { ++resets; }
  bool compensatesLatency() const override { return own; }
  void setCommandLatency(double s) override { latencySet = s; }
};

struct Position {
  double limit = 1e300;
  std::vector<std::string> columns() const { return {"x"}; }
  void sample(double, const Point& x, const Point&, const Input&, const Input&,
              std::span<double> out) const {
    out[0] = x[0];
  }
  std::string diverged(std::span<const double> row) const {
    return row[0] > limit ? "x above the limit" : "";
  }
};

TEST(GenericLoop, SeveralControlCallsPerSample) {
  const Integrator sys;
  RecordingPlant plant;
  plant.reset(pt(0.0), in(0.0));
  Stub ctrl;
  sim::LoopOptions lo;
  lo.period = 0.0025;
  lo.samplePeriod = 0.01;
  lo.duration = 0.1;
  const sim::LoopResult r = sim::runClosedLoop(sys, plant, ctrl, Zero{}, Position{}, lo);
  EXPECT_EQ(ctrl.resets, 1);
  ASSERT_EQ(r.rows(), 10u);
  EXPECT_EQ(r.stepUs.size(), 40u);
  ASSERT_EQ(ctrl.times.size(), 40u);
  for (std::size_t k = 0; k < ctrl.times.size(); ++k) {
    EXPECT_NEAR(ctrl.times[k], 0.0025 * static_cast<double>(k), 1e-12);
    // the plant was advanced to each call: ẋ = 1 from the first command on
    EXPECT_NEAR(ctrl.states[k], 0.0025 * static_cast<double>(k), 1e-9);
  }
  for (std::size_t k = 0; k < r.rows(); ++k)
    EXPECT_NEAR(r.at(k, r.column("t")), 0.01 * static_cast<double>(k), 1e-12);
  double total = 0.0;
  for (double d : plant.advances) total += d;
  EXPECT_NEAR(total, 0.1, 1e-12);
  EXPECT_NEAR(r.simTime, 0.1, 1e-12);
  // ẋ = 1 from the first command on: the last row is x(0.09), the end state x(0.1).
  EXPECT_NEAR(r.at(9, r.column("x")), 0.09, 1e-9);
  ASSERT_EQ(r.endMetrics.size(), 1u);
  EXPECT_NEAR(r.endMetrics[0], 0.1, 1e-9);
}

TEST(GenericLoop, LatencyIsPredictedForOrdinaryControllersOnly) {
  const Integrator sys;
  for (const bool own : {false, true}) {
    RecordingPlant plant;
    plant.latency_ = 0.02;
    plant.reset(pt(0.0), in(0.5));  // u0 acts until the first command arrives
    Stub ctrl;
    ctrl.own = own;
    sim::LoopOptions lo;
    lo.period = 0.01;
    lo.duration = 0.05;
    sim::runClosedLoop(sys, plant, ctrl, Zero{}, Position{}, lo);
    ASSERT_EQ(ctrl.times.size(), 5u);
    if (own) {
      EXPECT_DOUBLE_EQ(ctrl.latencySet, 0.02);
      EXPECT_NEAR(ctrl.times[2], 0.02, 1e-12);  // the measurement time
      EXPECT_NEAR(ctrl.states[0], 0.0, 1e-12);  // not predicted
    } else {
      EXPECT_DOUBLE_EQ(ctrl.latencySet, -1.0);
      EXPECT_NEAR(ctrl.times[2], 0.04, 1e-12);  // t + L
      // At t = 0 the prediction carries x over [0, 0.02] with u0 = 0.5 (actualInput()).
      EXPECT_NEAR(ctrl.states[0], 0.01, 1e-12);
      // At t = 0.02: x(0.02) = 0.01 (u0 acted), then [0.02, 0.03] with the t = 0 command (1)
      // and [0.03, 0.04] with the t = 0.01 command (1): 0.03.
      EXPECT_NEAR(ctrl.states[2], 0.03, 1e-9);
    }
  }
  {  // the predictor starts from the command the plant applies (the hook), not its measurement
    HookedPlant plant;
    plant.latency_ = 0.02;
    plant.reset(pt(0.0), in(0.5));
    Stub ctrl;
    sim::LoopOptions lo;
    lo.duration = 0.02;
    sim::runClosedLoop(sys, plant, ctrl, Zero{}, Position{}, lo);
    EXPECT_NEAR(ctrl.states[0], 0.01, 1e-12);  // 0.5 over 0.02 s, not 7
  }
  // Without compensation the own-latency controller is told 0.
  RecordingPlant plant;
  plant.latency_ = 0.02;
  plant.reset(pt(0.0), in(0.0));
  Stub ctrl;
  ctrl.own = true;
  sim::LoopOptions lo;
  lo.duration = 0.03;
  lo.latencyCompensation = false;
  sim::runClosedLoop(sys, plant, ctrl, Zero{}, Position{}, lo);
  EXPECT_DOUBLE_EQ(ctrl.latencySet, 0.0);
}

TEST(GenericLoop, InputRateRatioAndFirstFailure) {
  const Integrator sys;
  RecordingPlant plant;
  plant.reset(pt(0.0), in(0.0));
  Stub ctrl;
  ctrl.law = [](std::size_t k) { return k % 2 ? 0.0 : 0.25; };
  ctrl.fails = [](std::size_t k) { return k == 3 || k == 5; };
  sim::LoopOptions lo;
  lo.period = 0.005;  // two commands per sample
  lo.samplePeriod = 0.01;
  lo.duration = 0.1;
  lo.inputRateLimit = {50.0};
  const sim::LoopResult r = sim::runClosedLoop(sys, plant, ctrl, Zero{}, Position{}, lo);
  EXPECT_NEAR(r.rateLimitRatio, 0.25 / (50.0 * 0.005), 1e-9);
  EXPECT_EQ(r.solverFailures, 2);
  EXPECT_EQ(r.firstFailure, "t = 0.015 s: no solution");
  lo.inputRateLimit = {std::numeric_limits<double>::infinity()};
  RecordingPlant p2;
  p2.reset(pt(0.0), in(0.0));
  EXPECT_EQ(sim::runClosedLoop(sys, p2, ctrl, Zero{}, Position{}, lo).rateLimitRatio, 0.0);
}

TEST(GenericLoop, HowARunEnds) {
  const Integrator sys;
  sim::LoopOptions lo;
  lo.period = 0.01;
  lo.duration = 1.0;
  {  // diverged at a sample: the sample is the end state, not a row
    RecordingPlant plant;
    plant.reset(pt(0.0), in(0.0));
    Stub ctrl;
    const sim::LoopResult r =
        sim::runClosedLoop(sys, plant, ctrl, Zero{}, Position{.limit = 0.1049}, lo);
    EXPECT_TRUE(r.diverged);
    EXPECT_EQ(r.divergeReason, "x above the limit at t = 0.11 s");
    EXPECT_EQ(r.rows(), 11u);
    ASSERT_EQ(r.endMetrics.size(), 1u);
    EXPECT_NEAR(r.endMetrics[0], 0.11, 1e-9);
  }
  {  // the plant throws: the period's row is logged, no end state
    RecordingPlant plant;
    plant.failAt = 0.055;
    plant.reset(pt(0.0), in(0.0));
    Stub ctrl;
    const sim::LoopResult r = sim::runClosedLoop(sys, plant, ctrl, Zero{}, Position{}, lo);
    EXPECT_TRUE(r.diverged);
    EXPECT_EQ(r.divergeReason, "the plant left its envelope");
    EXPECT_EQ(r.rows(), 6u);
    EXPECT_TRUE(r.endMetrics.empty());
    EXPECT_NEAR(r.simTime, 0.05, 1e-12);
  }
  {  // the controller throws: the domain is named, the sample's row is logged with status -1
    RecordingPlant plant;
    plant.reset(pt(0.0), in(0.0));
    Stub ctrl;
    ctrl.throwAt = 3;
    const sim::LoopResult r = sim::runClosedLoop(sys, plant, ctrl, Zero{}, Position{}, lo);
    EXPECT_TRUE(r.diverged);
    EXPECT_EQ(r.divergeReason, "left the domain: outside the map");
    ASSERT_EQ(r.rows(), 4u);
    EXPECT_EQ(r.at(3, r.require("status")), -1.0);
    EXPECT_EQ(r.at(2, r.require("status")), 0.0);
    EXPECT_TRUE(r.endMetrics.empty());
  }
  lo.samplePeriod = -1.0;
  RecordingPlant plant;
  Stub ctrl;
  EXPECT_THROW(sim::runClosedLoop(sys, plant, ctrl, Zero{}, Position{}, lo), ConfigError);
  lo.samplePeriod = 1.0;  // few samples, but 1e9 controller calls
  lo.period = 1e-9;
  EXPECT_THROW(sim::runClosedLoop(sys, plant, ctrl, Zero{}, Position{}, lo), ConfigError);
}

}  // namespace
