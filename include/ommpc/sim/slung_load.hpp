#pragma once
/// \file slung_load.hpp
/// `ommpc sim slung-load`: a quadrotor carrying a cable-suspended load (models/slung_load.hpp)
/// through the generic closed loop (closed_loop.hpp), with two controllers of the same plant:
///  * `ommpc`: the on-manifold MPC of the coupled system R³×R³×SO(3)×S²×R³, tracking the
///    load's trajectory with the full reference state from differential flatness;
///  * `ommpc-unaware`: the plain quadrotor on-manifold MPC (models::Quadrotor, R³×R³×SO(3))
///    that ignores the load's dynamics: it knows the total mass (its thrust is scaled by it) and
///    flies the load's trajectory raised by the cable length, as a user without a load model
///    would.
///
/// Load trajectories (jets of order 6 in time: the reference's exact derivatives, see LoadPath):
///  * `figure-eight`: p_L = c + (a sin φ, (a/2) sin 2φ, 0), φ ramped in and out (C⁴ rate) to a
///    peak load speed √2 a φ̇ = `speed`, `loops` times around, hovering before and after;
///  * `transfer`: a rest-to-rest move of `distance` along x and then along y (a 90° turn),
///    each leg a C⁶ smooth step of `transfer_time`, the second starting `overlap` of it earlier
///    than the first ends (a rounded corner), hovering before and after (the residual swing is
///    scored in the final hover).
/// Reference (flatness of the slung load, Sreenath et al. 2013): q^d = −(p̈_L − g)/|p̈_L − g|,
/// ω^d = q^d × q̇^d, the quadrotor at p_L − L q^d with the thrust m_Q(p̈_Q − g) + m_L(p̈_L − g);
/// its attitude and body rate come from reference::QuadrotorReference given that thrust as an
/// effective flat output.
///
/// The plant integrates the coupled point-mass dynamics with external forces (RK4,
/// `substeps` per control period, R and q projected back on their manifolds); `realistic`
/// adds first-order thrust and rate lags, a command latency, linear air drag on the quadrotor
/// and the load (which neither controller models) and sensor noise.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "ommpc/config/schema.hpp"
#include "ommpc/control/command_history.hpp"
#include "ommpc/models/quadrotor.hpp"
#include "ommpc/models/slung_load.hpp"
#include "ommpc/reference/flatness.hpp"
#include "ommpc/reference/jet.hpp"
#include "ommpc/sim/closed_loop.hpp"

namespace ommpc::sim {

struct SlungLoadConfig {
  // sim
  std::string plant = "ideal";
  std::string trajectory = "figure-eight";
  std::uint64_t seed = 1;
  double period = 0.01;  ///< control period, s
  // model
  double quadMass = 1.0, loadMass = 0.4, cableLength = 1.0;
  // reference
  double height = 3.0;  ///< load altitude, m
  double hoverTime = 1.0;
  double size = 2.0;   ///< figure eight: a, m
  double speed = 2.0;  ///< figure eight: peak load speed, m/s
  int loops = 2;
  double rampTime = 2.0;
  double distance = 3.0;      ///< transfer: each leg, m
  double transferTime = 2.5;  ///< transfer: each leg, s
  double overlap = 0.3;       ///< transfer: fraction of a leg the legs overlap
  double settleTime = 4.0;    ///< transfer: hover after the move, s (residual swing scored)
  // mpc (load-aware)
  int horizon = 40;
  double dt = 0.02;
  double qPos = 2000.0, qVel = 20.0, qAtt = 10.0, qCable = 200.0, qCableRate = 20.0;
  double rThrust = 0.2, rRate = 0.5, terminalScale = 5.0;
  std::string discretization = "midpoint";
  bool latencyCompensation = true;
  // unaware (plain quadrotor MPC)
  int unawareHorizon = 20;
  double unawareDt = 0.01;
  double unawareQPos = 30.0, unawareQVel = 5.0, unawareQAtt = 10.0;  ///< tuned (docs)
  double unawareRThrust = 0.22, unawareRRate = 0.854;
  // plant
  int substeps = 10;
  double thrustLag = 0.02, rateLag = 0.03;     ///< s (realistic)
  double latency = 0.005;                      ///< s (realistic)
  double quadDrag = 0.1, loadDrag = 0.05;      ///< N per m/s (realistic)
  double sensorPos = 0.003, sensorVel = 0.01;  ///< m, m/s (realistic)
  double sensorAttDeg = 0.1, sensorCableDeg = 0.2, sensorCableRate = 0.01;  ///< (realistic)

  static constexpr double kMaxDuration = 600.0;  ///< s, the longest run validate() accepts

  static SlungLoadConfig load(const std::string& path);
  void read(const config::Reader& root);  ///< and root.finish()
  void write(std::ostream& os) const;
  void validate() const;  ///< ConfigError naming the key
  models::SlungLoadParams modelParams() const;
  /// The run's length: the trajectory's, with its hovers.
  double duration() const;
};

/// The key table of SlungLoadConfig (read, validate, write and `--keys` use it).
const config::Schema<SlungLoadConfig>& slungLoadSchema();

/// The load's trajectory as jets, exact up to the 6th derivative: the cable direction needs p̈_L,
/// the quadrotor's thrust p̈_Q = p̈_L − L q̈ (so p_L⁽⁴⁾), its jerk and snap (the reference body
/// rate and acceleration) two more.
class LoadPath {
 public:
  using J = reference::Jet<6>;
  explicit LoadPath(const SlungLoadConfig& cfg);
  std::string name() const { return kind_; }
  double duration() const { return duration_; }
  /// p_L(t) as jets, time clamped to [0, duration()].
  void position(double t, J (&p)[3]) const;
  /// End of the motion (the final hover starts here).
  double motionEnd() const { return motionEnd_; }

 private:
  std::string kind_;
  double duration_ = 0.0, motionEnd_ = 0.0;
  double h_, hover_, a_, rate_, ramp_, D_, T_, lag_;
  int loops_;
};

/// What the load-aware reference gives besides the state: the flat quantities of one time.
struct LoadKinematics {
  Eigen::Vector3d p, v;        ///< load
  Eigen::Vector3d q, w;        ///< cable direction and its angular velocity
  reference::FlatOutput quad;  ///< effective flat output of the quadrotor (a − g = F / m_Q)
};
LoadKinematics loadKinematics(const LoadPath& path, const models::SlungLoad& model, double t);

class SlungLoadReference final : public Reference<models::SlungLoad> {
 public:
  SlungLoadReference(const models::SlungLoad& model, std::shared_ptr<const LoadPath> path);
  void sample(double t, Point& x, Input& u) const override;
  double duration() const override { return path_->duration(); }
  std::string name() const override { return path_->name(); }
  const LoadPath& path() const { return *path_; }

 private:
  models::SlungLoad model_;
  std::shared_ptr<const LoadPath> path_;
  std::unique_ptr<reference::QuadrotorReference> quad_;
};

class SlungLoadPlant {
 public:
  using Point = models::SlungLoad::Point;
  using Input = models::SlungLoad::Input;
  SlungLoadPlant(const models::SlungLoad& model, const SlungLoadConfig& cfg);
  void reset(const Point& x, const Input& u);
  void command(const Input& u);
  void advance(double dt);
  const Point& trueState() const { return x_; }
  Point estimate();
  const Input& actualInput() const { return ua_; }
  double latency() const { return realistic_ ? latency_ : 0.0; }

 private:
  models::SlungLoad model_;
  bool realistic_;
  int substeps_;
  double thrustLag_, rateLag_, latency_, dragQ_, dragL_;
  Eigen::Matrix<double, 14, 1> noise_;  ///< tangent std of the estimate (realistic)
  std::mt19937_64 rng_;
  Point x_;
  Input ua_ = Input::Zero(), uc_ = Input::Zero();
  double t_ = 0.0;
  control::CommandHistory<Input> delay_;  ///< commands not yet acting (latency)
};
static_assert(Plant<SlungLoadPlant, models::SlungLoad>);

/// load_err (m), quad_err (m), att_err_deg, swing_deg (q from straight down), swing_err_deg
/// (q from q^d), tension (N).
struct SlungLoadMetrics {
  models::SlungLoad model;
  std::vector<std::string> columns() const {
    return {"load_err", "quad_err", "att_err_deg", "swing_deg", "swing_err_deg", "tension"};
  }
  void sample(double t, const models::SlungLoad::Point& x, const models::SlungLoad::Point& xr,
              const models::SlungLoad::Input& u, const models::SlungLoad::Input& ur,
              std::span<double> out) const;
  std::string diverged(std::span<const double> row) const;
};
static_assert(Metrics<SlungLoadMetrics, models::SlungLoad>);

/// The plain quadrotor MPC flying the load's trajectory raised by L, as a Controller of the
/// slung-load system (it reads the quadrotor's part of the state, see the file comment).
class UnawareController final : public Controller<models::SlungLoad> {
 public:
  UnawareController(const models::SlungLoad& model, std::shared_ptr<const LoadPath> path,
                    const SlungLoadConfig& cfg);
  ~UnawareController() override;
  std::string name() const override { return "ommpc-unaware"; }
  ControlOutput<models::SlungLoad> step(const Point& x, double t,
                                        const Reference<models::SlungLoad>& ref) override;

 private:
  struct Impl;
  models::SlungLoad model_;
  std::unique_ptr<Impl> impl_;
};

/// The controllers of `ommpc sim slung-load`: "ommpc", "ommpc-unaware".
const std::vector<std::string>& slungLoadControllers();

/// The load-aware controller's settings: Q = diag(q_pos I₃, q_vel I₃, q_att I₃, q_cable I₂,
/// q_cable_rate I₃), P = terminal_scale Q, R = diag(r_thrust, r_rate I₃), the model's input
/// bounds.
OnManifoldMpc<models::SlungLoad>::Settings slungLoadMpcSettings(const SlungLoadConfig& cfg);

struct SlungLoadRun {
  LoopResult loop;
  /// Max swing from vertical in the final hover (from 1 s after the motion); −1: the run
  /// stopped before it.
  double residualSwingDeg = 0.0;
  double loadErrFinalMean = 0.0;  ///< mean load error in the final hover, m (−1: none)
  double minTension = 0.0;        ///< N (< 0: the cable would have gone slack)
};

SlungLoadRun runSlungLoadSimulation(const SlungLoadConfig& cfg, const std::string& controller,
                                    const std::function<void(double)>& progress = {});

}  // namespace ommpc::sim
