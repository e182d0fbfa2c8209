// QuadrotorMpcConfig and QuadrotorSimConfig: their key tables (sections mpc, sim and, through
// QuadrotorPlantParams, plant of config/quadrotor.yaml), read, validate and write, and the weight
// presets.
#include <string>

#include "../util/text.hpp"
#include "ommpc/config/reader.hpp"
#include "ommpc/config/schema.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/sim/quadrotor_scenario.hpp"

namespace ommpc::sim {

namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;

Vec9 paperQab() {
  return models::paperStateWeight().diagonal();
}
Vec9 paperQc() {
  return (Vec9() << 100000, 100000, 25000, 80, 80, 80, 200, 200, 100).finished();
}

// The default weights: `ommpc tune --seeds 1,2` (3 sweeps, then 2 more from its result) on the
// realistic plant with the default model (rate-loop with the plant's rotor drag, N = 20,
// dt = 10 ms, 400 Hz, midpoint, about the plan), from the previous defaults, rounded to three
// digits, except the thrust weight: the search's 0.0478 made the thrust command chatter for at
// most 0.4 mm, and the previous 0.22 is kept (docs/tracking.md, "Weights").
Vec9 defaultQ() {
  return (Vec9() << 21400, 21400, 38400, 40.1, 40.1, 81.1, 162, 162, 114).finished();
}
Eigen::Vector4d defaultR() {
  return Eigen::Vector4d(0.22, 1.54, 1.54, 3.11);
}
Eigen::Vector4d defaultQInner() {
  return Eigen::Vector4d(0.217, 0.217, 0.217, 0.217);
}

}  // namespace

void QuadrotorMpcConfig::resolveWeights(const std::string& trajectory, Vec9& Q, Eigen::Vector4d& R,
                                        Vec9& P, Eigen::Vector4d* qIn) const {
  R = models::paperInputWeight().diagonal();
  if (qIn) *qIn = defaultQInner();
  if (weights == "custom") {
    Q = q;
    R = r;
    P = p;
    if (qIn) *qIn = qInner;
    return;
  }
  if (weights == "default") {
    Q = defaultQ();
    R = defaultR();
    P = Q;
    return;
  }
  // paper: its trajectory-(c) weights ("a higher position tracking accuracy") on the smooth
  // upright trajectories, its (a)/(b) weights on flips, steps, hover and files.
  const bool upright =
      trajectory == "accelerating-circle" || trajectory == "polynomial" || trajectory == "min-snap";
  const bool c = weights == "paper-c" || (weights == "paper" && upright);
  Q = c ? paperQc() : paperQab();
  P = Q;
}

const config::Schema<QuadrotorMpcConfig>& quadrotorMpcSchema() {
  using M = QuadrotorMpcConfig;
  // drag is hand-written: the word auto or a 3-vector.
  const config::Field<M>::Custom dragKey{
      [](const config::Reader& s, const std::string& k, M& c) {
        if (s.isScalar(k)) {
          std::string word;
          s.get(k, word, {"auto"});
          c.dragAuto = true;
        } else if (s.get(k, c.drag, 0.0, 100.0)) {
          c.dragAuto = false;
        }
      },
      [](config::Writer& w, const std::string& k, const M& c) {
        if (c.dragAuto)
          w.set(k, "auto");
        else
          w.set(k, c.drag);
      },
      [](const M& c) { return c.dragAuto ? std::string("auto") : config::formatVector(c.drag); },
      "auto | 3 x [0.0, 100.0]"};
  static const config::Schema<M> schema = [&] {
    config::Schema<M> s{
        {"", "horizon", &M::horizon, 1, 400, "prediction steps N"},
        {"", "dt", &M::dt, 1e-4, 1.0, "prediction step, s"},
        {"", "rate", &M::rate, 0.0, 10000.0, "control rate, Hz (0: one solve per dt)"},
        {"", "discretization", &M::discretization, {"euler", "midpoint"}, "discrete model"},
        {"",
         "model",
         &M::model,
         {"auto", "kinematic", "rate-loop"},
         "prediction model (auto: rate-loop on the realistic plant)"},
        {"", "tau_rate", &M::tauRate, 1e-3, 1.0, "rate-loop time constant of the model, s"},
        {"", "tau_thrust", &M::tauThrust, 1e-3, 1.0, "thrust time constant of the model, s"},
        {"", "tau_yaw", &M::tauYaw, 0.0, 10.0, "yaw rate-loop time constant, s (0: tau_rate)"},
        {"", "drag", dragKey, "linear rotor drag of the model, 1/s (auto: the plant's)"},
        {"",
         "weights",
         &M::weights,
         {"default", "paper", "paper-ab", "paper-c", "custom"},
         "weight preset (custom: q, r, p, q_inner)"},
        {"", "q", &M::q, 1e-9, 1e12, "state weights (weights: custom)"},
        {"", "r", &M::r, 1e-9, 1e12, "input weights (weights: custom)"},
        {"", "p", &M::p, 1e-9, 1e12, "terminal weights (weights: custom)"},
        {"", "q_inner", &M::qInner, 1e-9, 1e12, "lag-state weights (weights: custom)"},
        {"", "defect", &M::defect, "handle the reference defect c_k"},
        {"", "latency_compensation", &M::latencyCompensation,
         "predict the estimate over the command latency"},
        {"", "thrust_min", &M::thrustMin, 0.0, 200.0, "input bound, m/s^2"},
        {"", "thrust_max", &M::thrustMax, 0.1, 200.0, "input bound, m/s^2"},
        {"", "rate_max", &M::rateMax, 0.1, 100.0, "body-rate bound, rad/s"},
        {"",
         "linearize",
         &M::linearize,
         {"plan", "reference", "auto"},
         "linearization about the plan or the reference"},
        {"", "iterations", &M::iterations, 1, 100, "linearization iterations per step"},
        {"", "line_search", &M::lineSearch, "the SQP's line search"},
    };
    s.nest("constraints", &M::constraints, quadrotorConstraintSchema(),
           &QuadrotorConstraintConfig::read);
    return s;
  }();
  return schema;
}

const config::Schema<QuadrotorSimConfig>& quadrotorSimSchema() {
  using S = QuadrotorSimConfig;
  static const config::Schema<S> schema = [] {
    config::Schema<S> s{
        {"sim", "plant", &S::plant, {"ideal", "realistic"}, "the plant (truth) the MPC flies"},
        {"sim", "seed", &S::seed, "seed of the plant's noise"},
        {"sim", "settle", &S::settle, 0.0, 60.0, "flown after the trajectory's end, s"},
        {"sim", "diverge_distance", &S::divergeDistance, 0.01, 1e4,
         "position error that ends a run as diverged, m"},
    };
    s.nest("mpc", &S::mpc, quadrotorMpcSchema(), &QuadrotorMpcConfig::read);
    s.nest("plant", &S::plantParams, quadrotorPlantSchema(), &QuadrotorPlantParams::read);
    return s;
  }();
  return schema;
}

void QuadrotorMpcConfig::validate() const {
  quadrotorMpcSchema().validate(*this, "QuadrotorMpcConfig", "mpc.");  // every key's range
  if (!(rate == 0.0 || rate >= 1.0))
    throw ConfigError("mpc.rate must be 0 (one solve per dt) or lie in [1, 10000] Hz");
  if (rate > 0.0 && period() > dt * (1.0 + 1e-9))
    throw ConfigError("mpc.rate: the control period 1/rate must not exceed mpc.dt");
  if (!(tauYaw == 0.0 || tauYaw >= 1e-3))
    throw ConfigError("mpc.tau_yaw must be 0 (= tau_rate) or lie in [0.001, 10] s");
  if (!(drag.allFinite() && (drag.array() >= 0.0).all()))
    throw ConfigError("mpc.drag must be finite and >= 0");
  if (drag.x() != drag.y())
    throw ConfigError("mpc.drag: the drag-aware reference needs d_x == d_y (got [" +
                      ::ommpc::detail::formatNumber(drag.x()) + ", " +
                      ::ommpc::detail::formatNumber(drag.y()) + ", " +
                      ::ommpc::detail::formatNumber(drag.z()) + "])");
  if (!(thrustMin < thrustMax)) throw ConfigError("mpc.thrust_min must be below mpc.thrust_max");
  if (iterations > 1 && linearize == "reference")
    throw ConfigError(
        "mpc.iterations > 1 iterates the linearization about the plan; it needs "
        "mpc.linearize: plan or auto, not reference");
}

LinearizeAbout QuadrotorMpcConfig::linearizeAbout() const {
  if (linearize == "plan") return LinearizeAbout::Plan;
  if (linearize == "auto" && (iterations > 1 || constraints.anyState()))
    return LinearizeAbout::Plan;
  return LinearizeAbout::Reference;
}

void QuadrotorMpcConfig::read(const config::Reader& s) {
  quadrotorMpcSchema().read(s, *this);  // constraints: through QuadrotorConstraintConfig::read
  s.finish();
  validate();
}

void QuadrotorMpcConfig::write(config::Writer& w) const {
  quadrotorMpcSchema().write(w, *this);
}

QuadrotorSimConfig QuadrotorSimConfig::load(const std::string& path) {
  return config::loadFile<QuadrotorSimConfig>(path);
}

void QuadrotorSimConfig::read(const config::Reader& root) {
  quadrotorSimSchema().read(root, *this);  // plant and mpc: through their read()
  root.finish();
}

void QuadrotorSimConfig::write(std::ostream& os) const {
  config::Writer w;
  quadrotorSimSchema().write(w, *this);
  w.write(os, "ommpc sim quadrotor: the resolved configuration of this run");
}

}  // namespace ommpc::sim
