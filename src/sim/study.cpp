#include "ommpc/sim/study.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "ommpc/errors.hpp"
#include "ommpc/reference/flatness.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/compare.hpp"
#include "ommpc/sim/quadrotor_plant.hpp"

namespace ommpc::sim {

std::vector<std::string> trackingTrajectories() {
  return {"helix-flips", "vertical-circle-flips", "accelerating-circle", "min-snap", "polynomial"};
}

std::vector<StudyCell> evaluateController(const QuadrotorSimConfig& base,
                                          const std::string& controller,
                                          const std::vector<std::string>& trajectories,
                                          const std::vector<std::uint64_t>& seeds) {
  if (seeds.empty()) throw ConfigError("study: no seeds");
  const reference::TrajectoryOptions topt = trajectoryOptions(base);
  const models::Quadrotor model = vehicleModel(base);
  std::vector<StudyCell> cells;
  for (const auto& tname : trajectories) {
    const reference::TrajectoryPtr traj = reference::makeTrajectory(tname, topt);
    const reference::QuadrotorReference ref(traj, model);
    StudyCell c;
    c.trajectory = traj->name();
    c.controller = controller;
    for (const std::uint64_t seed : seeds) {
      QuadrotorSimConfig cfg = base;
      cfg.seed = seed;
      const auto ctrl = makeComparisonController(controller, cfg, model, traj->name());
      const QuadrotorSummary s = runQuadrotorClosedLoop(cfg, ref, *ctrl);
      c.posErrMean += s.posErrMean;
      c.attErrMeanDeg += s.attErrMeanDeg;
      c.stepUsP99 = std::max(c.stepUsP99, s.stepUsP99);
      ++c.runs;
      if (s.diverged || s.solverFailures > 0) ++c.failedRuns;
    }
    c.posErrMean /= c.runs;
    c.attErrMeanDeg /= c.runs;
    cells.push_back(c);
  }
  return cells;
}

BiasFloor estimateBiasFloor(const QuadrotorSimConfig& cfg,
                            const std::vector<std::uint64_t>& seeds) {
  BiasFloor f;
  if (seeds.empty()) return f;
  for (const std::uint64_t seed : seeds) {
    const QuadrotorPlant plant(cfg.plantParams, cfg.plant, seed);
    const Eigen::Matrix<double, 9, 1> b = plant.estimateBias();
    f.position += b.head<3>().norm();
    f.attitudeDeg += b.tail<3>().norm() * 180.0 / std::numbers::pi;
  }
  f.position /= static_cast<double>(seeds.size());
  f.attitudeDeg /= static_cast<double>(seeds.size());
  return f;
}

double trackingCost(const std::vector<StudyCell>& cells) {
  if (cells.empty()) return 0.0;
  double j = 0.0;
  for (const auto& c : cells)
    j += c.posErrMean / 0.01 + c.attErrMeanDeg / 5.0 + 100.0 * c.failedRuns;
  return j / static_cast<double>(cells.size());
}

namespace {

// Weight groups: (vector, first index, count). Vector 0: q (9), 1: r (4), 2: q_inner (4).
struct Group {
  const char* name;
  int vec, first, count;
};
constexpr Group kGroups[] = {
    {"position xy", 0, 0, 2}, {"position z", 0, 2, 1},  {"velocity xy", 0, 3, 2},
    {"velocity z", 0, 5, 1},  {"attitude xy", 0, 6, 2}, {"attitude z", 0, 8, 1},
    {"thrust", 1, 0, 1},      {"rate xy", 1, 1, 2},     {"rate z", 1, 3, 1},
    {"lag rates", 2, 0, 3},   {"lag thrust", 2, 3, 1},
};

double& weight(QuadrotorMpcConfig& m, int vec, int i) {
  if (vec == 0) return m.q[i];
  if (vec == 1) return m.r[i];
  return m.qInner[i];
}

}  // namespace

TuneResult tuneWeights(const QuadrotorSimConfig& cfg, const TuneOptions& opt,
                       const std::function<void(const std::string&)>& log) {
  if (opt.sweeps < 1 || !(opt.factor > 1.0))
    throw ConfigError("tune: sweeps must be >= 1 and factor > 1");
  const std::vector<std::string> trajs =
      opt.trajectories.empty() ? trackingTrajectories() : opt.trajectories;
  QuadrotorSimConfig work = cfg;
  // start from the weights the configuration resolves (for the first trajectory)
  Eigen::Matrix<double, 9, 1> Q, P;
  Eigen::Vector4d R, qIn;
  cfg.mpc.resolveWeights(trajs.front(), Q, R, P, &qIn);
  work.mpc.weights = "custom";
  work.mpc.q = Q;
  work.mpc.r = R;
  work.mpc.p = Q;
  work.mpc.qInner = qIn;
  const bool lagged = work.mpc.model != "kinematic";
  TuneResult res;
  auto cost = [&](const QuadrotorSimConfig& c) {
    ++res.evaluations;
    return trackingCost(evaluateController(c, "ommpc", trajs, opt.seeds));
  };
  double best = cost(work);
  res.initialCost = best;
  const auto say = [&](const std::string& s) {
    if (log) log(s);
  };
  {
    std::ostringstream o;
    o << "start: cost " << std::setprecision(5) << best;
    say(o.str());
  }
  double step = opt.factor;
  for (int sweep = 0; sweep < opt.sweeps; ++sweep) {
    for (const Group& g : kGroups) {
      if (g.vec == 2 && !lagged) continue;
      for (const double f : {step, 1.0 / step}) {
        QuadrotorSimConfig trial = work;
        for (int i = 0; i < g.count; ++i) weight(trial.mpc, g.vec, g.first + i) *= f;
        trial.mpc.p = trial.mpc.q;
        const double j = cost(trial);
        std::ostringstream o;
        o << "sweep " << sweep + 1 << ", " << g.name << " x" << std::setprecision(3) << f
          << ": cost " << std::setprecision(5) << j << (j < best ? "  (kept)" : "");
        say(o.str());
        if (j < best) {
          best = j;
          work = trial;
          break;
        }
      }
    }
    step = std::sqrt(step);
  }
  res.best = work.mpc;
  res.bestCost = best;
  return res;
}

std::vector<AblationVariant> ablationVariants(const QuadrotorMpcConfig& tuned) {
  std::vector<AblationVariant> v;
  QuadrotorMpcConfig m = tuned;
  m.horizon = 8;
  m.dt = 0.01;
  m.rate = 0.0;
  m.discretization = "euler";
  m.model = "kinematic";
  m.weights = "paper";
  m.linearize = "reference";
  m.iterations = 1;  // the reference linearization is one QP per step
  m.dragAuto = false;
  m.drag.setZero();
  v.push_back(
      {"paper", "the paper: N = 8, dt = 10 ms, 100 Hz, x + dt f, kinematic model without drag", m});
  m.rate = 400.0;
  v.push_back({"+ rate", "+ control at 400 Hz (prediction still dt = 10 ms, N = 8)", m});
  m.discretization = "midpoint";
  v.push_back({"+ midpoint", "+ second-order midpoint discretization on the manifold", m});
  m.model = "rate-loop";
  m.horizon = tuned.horizon;
  m.weights = "paper-ab";
  v.push_back(
      {"+ rate-loop model",
       "+ the rate-loop-aware model (tau_rate, tau_thrust), N = " + std::to_string(tuned.horizon) +
           ", the paper's (a)/(b) weights on every trajectory (its (c) weights make this "
           "longer-horizon MPC diverge)",
       m});
  m.dragAuto = tuned.dragAuto;
  m.drag = tuned.drag;
  v.push_back({"+ rotor drag",
               "+ the rotor drag in the model and the shared reference (mpc.drag, default auto: "
               "the plant's)",
               m});
  m = tuned;
  m.linearize = "reference";
  m.iterations = 1;
  v.push_back({"+ tuned weights", "+ the default weights of `ommpc tune`", m});
  m = tuned;
  v.push_back({"+ plan linearization",
               "+ one real-time iteration about the shifted plan instead of the reference (the "
               "default)",
               m});
  return v;
}

}  // namespace ommpc::sim
