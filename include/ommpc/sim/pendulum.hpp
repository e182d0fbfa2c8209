#pragma once
/// \file pendulum.hpp
/// `ommpc sim pendulum`: the paper's 3-D pendulum / pointing device (models/pendulum.hpp) flown
/// through the generic closed loop (closed_loop.hpp). The reference sweeps meridians through
/// both poles and across the equator, where S²'s tangent basis switches:
///   q^d(t) = Rz(ψ(t)) (sin φ(t), 0, cos φ(t)),  φ = Ω t + a sin(ν t),  ψ = b sin(μ t),
///   ω^d = ψ̇ e₃ + φ̇ Rz(ψ) e₂,  u^d = ω̇^d + γ q^d × e₃,
/// starting at the north pole; the pendulum starts `start_angle_deg` away from it at rest. The
/// plant integrates the true dynamics (RK4 in the embedding, q renormalized, `substeps` per
/// control period); `realistic` adds an actuator lag, a latency, a random disturbance torque
/// and sensor noise.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <random>
#include <string>

#include "ommpc/config/schema.hpp"
#include "ommpc/control/command_history.hpp"
#include "ommpc/models/pendulum.hpp"
#include "ommpc/sim/closed_loop.hpp"

namespace ommpc::sim {

struct PendulumConfig {
  // sim
  std::string plant = "ideal";
  std::uint64_t seed = 1;
  double duration = 10.0;       ///< s
  double startAngleDeg = 90.0;  ///< initial error from q^d(0), deg (0 to 180)
  double period = 0.01;         ///< control period, s
  double settleTime = 1.5;      ///< s: the tracking error is scored after it
  // model
  double gravityOverLength = 0.0;  ///< γ = g / l, 1/s²
  // reference
  double meridianRate = 2.0;  ///< Ω, rad/s
  double wobble = 0.3;        ///< a, rad
  double wobbleRate = 1.5;    ///< ν, rad/s
  double swing = 0.6;         ///< b, rad
  double swingRate = 0.7;     ///< μ, rad/s
  // mpc
  int horizon = 30;
  double dt = 0.01;
  double qAngle = 1000.0, qRate = 1.0, r = 0.01, terminalScale = 10.0;
  double accelMax = 40.0;  ///< |u_i| bound, rad/s²
  std::string discretization = "midpoint";
  bool latencyCompensation = true;
  // plant
  int substeps = 10;
  double actuatorLag = 0.02;     ///< s (realistic)
  double latency = 0.005;        ///< s (realistic)
  double disturbance = 0.5;      ///< std of the disturbance acceleration, rad/s² (realistic)
  double sensorAngleDeg = 0.05;  ///< std of the direction noise, deg (realistic)
  double sensorRate = 0.01;      ///< std of the rate noise, rad/s (realistic)

  static PendulumConfig load(const std::string& path);
  void read(const config::Reader& root);  ///< and root.finish()
  void write(std::ostream& os) const;
  void validate() const;  ///< ConfigError naming the key
};

/// The key table of PendulumConfig (read, validate, write and `--keys` all use it).
const config::Schema<PendulumConfig>& pendulumSchema();

class PendulumReference final : public Reference<models::Pendulum> {
 public:
  PendulumReference(const models::Pendulum& model, const PendulumConfig& cfg);
  void sample(double t, Point& x, Input& u) const override;
  double duration() const override { return duration_; }
  std::string name() const override { return "pole-sweep"; }
  /// How many times q^d passes a pole (±e₃) on [0, duration], the start included.
  int polePasses() const;

 private:
  models::Pendulum model_;
  double Om_, a_, nu_, b_, mu_, duration_;
};

class PendulumPlant {
 public:
  using Point = models::Pendulum::Point;
  using Input = models::Pendulum::Input;
  PendulumPlant(const models::Pendulum& model, const PendulumConfig& cfg);
  void reset(const Point& x, const Input& u);
  void command(const Input& u);
  void advance(double dt);
  const Point& trueState() const { return x_; }
  Point estimate();
  const Input& actualInput() const { return ua_; }
  double latency() const { return realistic_ ? latency_ : 0.0; }

 private:
  models::Pendulum model_;
  bool realistic_;
  int substeps_;
  double lag_, latency_, dist_, sensorAngle_, sensorRate_;
  std::mt19937_64 rng_;
  Point x_;
  Input ua_ = Input::Zero(), uc_ = Input::Zero();
  double t_ = 0.0;
  control::CommandHistory<Input> delay_;  ///< commands not yet acting (latency)
};
static_assert(Plant<PendulumPlant, models::Pendulum>);

/// angle_err_deg (geodesic), rate_err (|ω − ω^d|, rad/s), input_norm (|u|, rad/s²).
struct PendulumMetrics {
  std::vector<std::string> columns() const { return {"angle_err_deg", "rate_err", "input_norm"}; }
  void sample(double t, const models::Pendulum::Point& x, const models::Pendulum::Point& xr,
              const models::Pendulum::Input& u, const models::Pendulum::Input& ur,
              std::span<double> out) const;
  std::string diverged(std::span<const double> row) const;
};
static_assert(Metrics<PendulumMetrics, models::Pendulum>);

struct PendulumRun {
  LoopResult loop;
  double timeTo1Deg = -1.0;          ///< first t after which the error stays ≤ 1° (−1: never)
  double errAfter1DegMeanDeg = 0.0;  ///< mean error from timeTo1Deg on (the decay included)
  /// Mean and max error from sim.settle_time on (the tracking once the start is forgotten).
  double errAfterSettleMeanDeg = 0.0, errAfterSettleMaxDeg = 0.0;
  int polePasses = 0;
};

PendulumRun runPendulumSimulation(const PendulumConfig& cfg,
                                  const std::function<void(double)>& progress = {});

}  // namespace ommpc::sim
