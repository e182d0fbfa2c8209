// The loop: check the flow against the physics, then fly the device through both poles with
// the generic closed loop of ommpc, and print the summary. Exit code 0 when it tracked.
#include <cmath>
#include <iostream>
#include <numbers>
#include <ommpc/sim/closed_loop.hpp>
#include <ommpc/system/check_flow.hpp>
#include <random>

#include "system.hpp"

using Point = PointingDevice::Point;
using Input = PointingDevice::Input;

// The reference: a great circle through both poles at 2 rad/s; ω^d along e₂ is constant, so
// u^d only cancels the damping.
class PoleSweep final : public ommpc::sim::Reference<PointingDevice> {
 public:
  explicit PoleSweep(double damping) : c_(damping) {}
  void sample(double t, Point& x, Input& u) const override {
    const double phi = 2.0 * t;
    x.get<"q">() = ommpc::UnitVector3::fromUnitUnchecked({std::sin(phi), 0.0, std::cos(phi)});
    x.get<"w">() = Eigen::Vector3d(0.0, 2.0, 0.0);
    u = c_ * x.get<"w">();
  }
  double duration() const override { return 8.0; }
  std::string name() const override { return "pole-sweep"; }

 private:
  double c_;
};

// The plant: the true dynamics, integrated with fine midpoint steps on the manifold.
class Plant {
 public:
  explicit Plant(const PointingDevice& s) : s_(s) {}
  void reset(const Point& x, const Input& u) { x_ = x, u_ = u; }
  void command(const Input& u) { u_ = u; }
  void advance(double dt) {
    for (int i = 0; i < 20; ++i)
      x_ = ommpc::discreteStep(s_, x_, u_, dt / 20, ommpc::Discretization::Midpoint);
  }
  const Point& trueState() const { return x_; }
  Point estimate() const { return x_; }
  const Input& actualInput() const { return u_; }
  double latency() const { return 0.0; }

 private:
  PointingDevice s_;
  Point x_;
  Input u_ = Input::Zero();
};

// The metrics: the direction error in degrees.
struct Metrics {
  std::vector<std::string> columns() const { return {"angle_err_deg"}; }
  void sample(double, const Point& x, const Point& xr, const Input&, const Input&,
              std::span<double> out) const {
    const Eigen::Vector3d &q = x.get<"q">().vector(), &qr = xr.get<"q">().vector();
    out[0] = std::atan2(q.cross(qr).norm(), q.dot(qr)) * 180.0 / std::numbers::pi;
  }
  std::string diverged(std::span<const double> row) const {
    return std::isfinite(row[0]) ? "" : "non-finite error";
  }
};

int main() {
  const PointingDevice sys;
  // 1. Does f mean what ⊕ expects? Compare with q̇ = ω × q, ω̇ = u − c ω.
  const auto report = ommpc::checkFlow(sys, [&](const Point& x, const Input& u) {
    Eigen::Matrix<double, 6, 1> d;
    d << x.get<"w">().cross(x.get<"q">().vector()), u - sys.damping * x.get<"w">();
    return d;
  });
  if (!report.ok) {
    std::cerr << report.message << "\n";
    return 1;
  }
  // 2. The controller: 100 Hz, N = 30, the midpoint model, |u_i| ≤ 40 rad/s².
  ommpc::OnManifoldMpc<PointingDevice>::Settings set;
  set.horizon = 30;
  set.dt = 0.01;
  set.discretization = ommpc::Discretization::Midpoint;
  set.Q.diagonal() << 100, 100, 1, 1, 1;
  set.P = 10 * set.Q;
  set.R = 0.01 * Eigen::Matrix3d::Identity();
  set.uMin = Input::Constant(-40);
  set.uMax = Input::Constant(40);
  ommpc::sim::MpcController<PointingDevice> ctrl(sys, set);
  std::cout << "jacobians: " << ommpc::toString(ctrl.mpc().jacobianMethod()) << "\n";
  // 3. Start 90° off the reference, at rest, and run the loop.
  Plant plant(sys);
  Point x0 = sys.manifold().identity();
  x0.get<"q">() = ommpc::UnitVector3::fromDirection({0.0, 1.0, 0.0});
  x0.get<"w">().setZero();
  plant.reset(x0, Input::Zero());
  const PoleSweep ref(sys.damping);
  ommpc::sim::LoopOptions opt;
  opt.period = 0.01;
  opt.duration = ref.duration();
  ommpc::sim::LoopResult r = ommpc::sim::runClosedLoop(sys, plant, ctrl, ref, Metrics{}, opt);
  r.robot = "pointing-device";
  r.plant = "ideal";
  std::cout << ommpc::sim::loopSummaryJson(r) << "\n";
  // Tracked: within 1° after 2 s, no solver failure.
  const auto err = r.series("angle_err_deg");
  double worst = 0.0;
  for (std::size_t k = 200; k < err.size(); ++k) worst = std::max(worst, err[k]);
  std::cout << "worst error after 2 s: " << worst << " deg\n";
  return (r.solverFailures == 0 && !r.diverged && worst < 1.0) ? 0 : 1;
}
