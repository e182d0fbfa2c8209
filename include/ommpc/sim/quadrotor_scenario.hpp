#pragma once
/// \file
/// The quadrotor closed loop of `ommpc sim quadrotor`: a trajectory turned into a flatness
/// reference, the on-manifold MPC (100 Hz, N = 8, the paper's weights by default) flying a
/// plant (ideal: the MPC's own model; realistic: rigid body, rate loop, motors, drag, latency,
/// estimation noise), with the metrics of the summary and a per-step log.
///
/// Time line of one control period [t, t + Δt): the estimate x̂(t) is read, predicted over the
/// configured latency with the model and the commands still in flight (latency compensation),
/// the MPC is solved against the reference window starting at t + latency, and the command is
/// handed to the plant, which applies it after its latency and integrates to t + Δt.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "ommpc/control/quadrotor_controller.hpp"
#include "ommpc/io/columns.hpp"
#include "ommpc/models/quadrotor.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/reference/trajectory.hpp"
#include "ommpc/sim/quadrotor_constraints_config.hpp"
#include "ommpc/sim/quadrotor_plant.hpp"
#include "ommpc/sim/run_totals.hpp"

namespace ommpc::config {
class Reader;
class Writer;
template <class C>
class Schema;
}  // namespace ommpc::config

namespace ommpc::sim {

/// The MPC's settings (section `mpc:` of the configuration).
struct QuadrotorMpcConfig {
  int horizon = 20;
  double dt = 0.01;
  /// Control rate, Hz: how often the MPC is solved (0: 1/dt, one solve per prediction step).
  double rate = 400.0;
  /// "euler" (the paper's x ⊕ Δt f) or "midpoint" (second order on the manifold).
  std::string discretization = "midpoint";
  /// "kinematic" (the paper's model, commands applied at once), "rate-loop" (plans through
  /// the first-order rate-loop and thrust lags tau_rate, tau_thrust) or "auto": rate-loop on
  /// the realistic plant, kinematic on the ideal one (whose inner loop is instantaneous).
  std::string model = "auto";
  /// The model `model` names on `plant`.
  std::string resolvedModel(PlantMode plant) const {
    if (model != "auto") return model;
    return plant == PlantMode::Realistic ? "rate-loop" : "kinematic";
  }
  double tauRate = 0.03;
  double tauThrust = 0.02;
  /// The yaw axis's rate-loop time constant, s (0: tau_rate). Yaw is slow on a quadrotor (drag
  /// moment, last in the mixer's priority); config/recovery.yaml sets it.
  double tauYaw = 0.0;
  /// Linear rotor drag D = diag(d_x, d_y, d_z), 1/s (d_x == d_y), that the MPC's model and the
  /// shared flatness reference (vehicleModel) assume, when dragAuto is false; [0, 0, 0]: none
  /// (the paper's model).
  Eigen::Vector3d drag = Eigen::Vector3d::Zero();
  /// `drag: auto` (the default): the realistic plant's linear drag (plant.drag.linear, d_x and
  /// d_y averaged), as `ommpc identify` recovers it from a log; none on the ideal plant, which
  /// has no drag. QuadrotorSimConfig::modelDrag resolves it.
  bool dragAuto = true;
  /// Weights on the lag states' errors (δω_x, δω_y, δω_z, δa_T) of the rate-loop model
  /// (with weights: custom; the presets have their own).
  Eigen::Vector4d qInner = Eigen::Vector4d(1.0, 1.0, 1.0, 1.0);
  /// The control period, s (1/rate, or dt when rate is 0).
  double period() const { return rate > 0.0 ? 1.0 / rate : dt; }
  /// "default": one set for every trajectory, found by `ommpc tune` (docs/tracking.md);
  /// "paper": the paper's choice per trajectory (its trajectory-(c) weights on
  /// accelerating-circle, polynomial and min-snap, its (a)/(b) weights elsewhere); "paper-ab",
  /// "paper-c": those sets; "custom": q, r, p and q_inner below.
  std::string weights = "default";
  Eigen::Matrix<double, 9, 1> q = models::paperStateWeight().diagonal();
  Eigen::Vector4d r = models::paperInputWeight().diagonal();
  Eigen::Matrix<double, 9, 1> p = models::paperStateWeight().diagonal();
  bool defect = true;               ///< handle the reference defect c_k (false: the paper's QP)
  bool latencyCompensation = true;  ///< predict the estimate over the plant's command latency
  double thrustMin = 0.5;           ///< input bounds, m/s² and rad/s
  double thrustMax = 39.0;
  double rateMax = 12.0;
  /// What the error system, the cost and the constraint rows are linearized about: "plan"
  /// (the default: the previous plan shifted and rolled out from the estimate, one real-time
  /// iteration per step, docs/mpc.md), "reference" (the paper's linearization along the
  /// reference) or "auto" (plan when a state constraint is set or iterations > 1).
  std::string linearize = "plan";
  LinearizeAbout linearizeAbout() const;
  /// Iterations of the linearization per control step (SqpSettings::maxIterations): 1 is the
  /// real-time iteration; > 1 (SQP) needs linearize plan or auto.
  int iterations = 1;
  bool lineSearch = true;  ///< the SQP's line search on the rollout's merit (false: full steps)
  /// Robot constraints and input-rate limits (section `constraints:`; none by default).
  QuadrotorConstraintConfig constraints{};
  /// The weights actually used for a trajectory name (q_inner: the lag states' weights).
  void resolveWeights(const std::string& trajectory, Eigen::Matrix<double, 9, 1>& Q,
                      Eigen::Vector4d& R, Eigen::Matrix<double, 9, 1>& P,
                      Eigen::Vector4d* qInner = nullptr) const;
  void read(const config::Reader& section);
  void write(config::Writer& w) const;
  void validate() const;
};

/// Everything `ommpc sim quadrotor` runs with: sections `plant:`, `mpc:`, `sim:`.
struct QuadrotorSimConfig {
  PlantMode plant = PlantMode::Realistic;
  std::uint64_t seed = 1;
  double settle = 0.5;           ///< seconds flown after the trajectory's end (reference held)
  double divergeDistance = 5.0;  ///< position error that ends a run as diverged, m
  QuadrotorPlantParams plantParams{};
  QuadrotorMpcConfig mpc{};
  /// Record the controller's predicted positions in each log row (QuadrotorLogRow::predicted,
  /// for the 3-D replay). Not a configuration key: set by `--replay`; off, no run pays for it.
  bool logPrediction = false;
  /// Defaults, then the file's values (every key validated; ConfigError names file and key).
  static QuadrotorSimConfig load(const std::string& path);
  void read(const config::Reader& root);
  void write(std::ostream& os) const;  ///< the resolved configuration as YAML
  /// The rotor drag of the MPC's model and of the shared reference: mpc.drag, or with
  /// `drag: auto` the plant's linear drag on the realistic plant (d_x, d_y averaged, as the
  /// drag-aware reference needs d_x == d_y) and none on the ideal plant.
  Eigen::Vector3d modelDrag() const;
};
/// The key tables: of QuadrotorMpcConfig (section mpc:, with constraints:) and of everything
/// (sim:, mpc:, plant:), which reads, writes and lists (`ommpc sim quadrotor --keys`) the file.
const config::Schema<QuadrotorMpcConfig>& quadrotorMpcSchema();
const config::Schema<QuadrotorSimConfig>& quadrotorSimSchema();

/// One control period of the log (written as CSV by writeCsvLog).
struct QuadrotorLogRow {
  double t = 0;
  Eigen::Vector3d p, pRef, v, vRef, omega;
  Eigen::Quaterniond q, qRef;
  Eigen::Vector4d u, uRef;  ///< command and reference input (a_T, ω)
  double thrustActual = 0;  ///< mass-normalized collective thrust of the plant, m/s²
  double posErr = 0, attErrDeg = 0;
  double stepUs = 0;
  int iterations = 0;
  int status = 0;  ///< 0: the controller's last step succeeded, 1: it reported a failure
  /// The controller's predicted positions after its last step (k = 0..N), with
  /// QuadrotorSimConfig::logPrediction only; not in the CSV log.
  std::vector<Eigen::Vector3d> predicted;
};

/// The summary printed by `ommpc sim quadrotor` (JSON keys in quadrotorSummaryJson).
struct QuadrotorSummary : RunTotals {
  std::string trajectory, controller, plant;
  double posErrMean = 0, posErrRms = 0, posErrMax = 0;
  double attErrMeanDeg = 0, attErrMaxDeg = 0;
  double rollTurnDeg = 0, pitchTurnDeg = 0;  ///< |∫ω_x dt|, |∫ω_y dt| (body frame)
  double maxThrustG = 0, maxRateDps = 0;
  /// The metrics are taken on [0, metricsEnd] (the trajectory, then sim.settle with the
  /// reference held; shorter when the run diverged).
  double metricsEnd = 0;
  double trajectoryDuration = 0;
  /// |v| of the reference at its end: a trajectory that ends in motion makes the held reference
  /// stop dead, which the vehicle cannot (the settle time then measures the crash).
  double finalReferenceSpeed = 0;
  double controlPeriod = 0;  ///< s, the controller's
  /// Constraint margins of the true state over the metric samples (quadrotor_constraints_config):
  /// the largest tilt and speed, the smallest clearance to a keep-out (inf without one) and
  /// above the floor (inf without one), the largest distance outside the geofence.
  double maxTiltDeg = 0, maxSpeed = 0;
  double minClearance = std::numeric_limits<double>::infinity();
  double minFloorMargin = std::numeric_limits<double>::infinity();
  double geofenceExcess = 0;
  /// The largest |Δu_i| / (limit_i · elapsed) over consecutive commands and rate-limited
  /// inputs: ≤ 1 when the input-rate limits held (0 without limits).
  double rateLimitRatio = 0;
};

/// The speed above which a trajectory counts as ending in motion, m/s.
inline constexpr double kEndInMotionSpeed = 0.05;

/// Metrics and log rows are taken every kMetricPeriod seconds, whatever the controller's rate.
inline constexpr double kMetricPeriod = 0.01;

/// The MPC's model with the configuration's input bounds.
models::Quadrotor vehicleModel(const QuadrotorSimConfig& cfg);
/// Trajectory options whose vehicle limits are the model's (a file's thrust is checked against
/// them).
reference::TrajectoryOptions trajectoryOptions(const QuadrotorSimConfig& cfg);
/// The on-manifold MPC configured by `cfg.mpc` (weights resolved for `trajectory`).
control::QuadrotorControllerPtr makeOmmpcController(const QuadrotorSimConfig& cfg,
                                                    const models::Quadrotor& model,
                                                    const std::string& trajectory,
                                                    const std::string& name = "ommpc");

/// Any controller flying the plant of `cfg` along `ref`, through the generic loop
/// (sim::runClosedLoop: metrics and log every kMetricPeriod, the controller at its period).
/// With cfg.mpc.latencyCompensation the estimate is predicted over the plant's command latency
/// and the controller is asked for time t + latency, except a controller that
/// compensatesLatency(): it is told the latency and gets the estimate at t. The plant starts on
/// the reference at rest, or in `start` (QuadrotorPlant::reset(state, hover)).
QuadrotorSummary runQuadrotorClosedLoop(const QuadrotorSimConfig& cfg,
                                        const reference::QuadrotorReference& ref,
                                        control::QuadrotorController& controller,
                                        std::vector<QuadrotorLogRow>* log = nullptr,
                                        const std::function<void(double)>& progress = {},
                                        const PlantState* start = nullptr);

/// The on-manifold MPC on one trajectory.  `progress(fraction)` is called now and then.
QuadrotorSummary runQuadrotorSimulation(const QuadrotorSimConfig& cfg,
                                        const reference::TrajectoryPtr& trajectory,
                                        std::vector<QuadrotorLogRow>* log = nullptr,
                                        const std::function<void(double)>& progress = {});

/// The CSV log: one header line, one row per 10-ms sample (kMetricPeriod).
void writeCsvLog(std::ostream& os, const std::vector<QuadrotorLogRow>& rows);
/// The log's columns with their units (docs/logs.md): what writeCsvLog writes, and the HDF5 log.
io::ColumnTable quadrotorLogTable(const std::vector<QuadrotorLogRow>& rows);
/// The summary as one JSON object (stable keys, documented in docs/cli.md).
std::string quadrotorSummaryJson(const QuadrotorSummary& s);

}  // namespace ommpc::sim
