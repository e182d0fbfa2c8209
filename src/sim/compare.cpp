#include "ommpc/sim/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../util/text.hpp"
#include "ommpc/control/attitude_mpc.hpp"
#include "ommpc/control/euler_mpc.hpp"
#include "ommpc/control/geometric.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/io/files.hpp"

namespace ommpc::sim {

namespace {

// The paper's OMMPC set-up (its weights, N, Δt, bounds), which the Euler-angle MPC was built to
// mirror: the default ommpc's longer horizon and tuned weights belong to its rate-loop model; on
// this kinematic model they destabilize the loop (as they do OMMPC's own kinematic variant,
// docs/tracking.md).
control::QuadrotorControllerPtr makeEulerMpcLikePaper(const QuadrotorSimConfig& cfg,
                                                      const std::string& trajectory) {
  control::EulerMpcParams p;
  Eigen::Matrix<double, 9, 1> Q, P;
  Eigen::Vector4d R;
  QuadrotorMpcConfig paper = cfg.mpc;
  if (paper.weights == "default") paper.weights = "paper";
  if (cfg.mpc.resolvedModel(cfg.plant) == "rate-loop") paper.horizon = 8;
  paper.resolveWeights(trajectory, Q, R, P);
  p.q = Q;
  p.r = R;
  p.p = P;
  p.horizon = paper.horizon;
  p.dt = cfg.mpc.dt;
  p.thrustMin = cfg.mpc.thrustMin;
  p.thrustMax = cfg.mpc.thrustMax;
  p.rateMax = cfg.mpc.rateMax;
  p.defect = cfg.mpc.defect;
  p.drag = cfg.modelDrag();  // the rotor drag of the shared reference's model (mpc.drag)
  return control::makeEulerMpc(p);
}

// The iterations of the comparison's ommpc-sqp (docs/mpc.md: where more stop paying).
constexpr int kSqpIterations = 3;

}  // namespace

const std::vector<ComparisonController>& comparisonRegistry() {
  static const std::vector<ComparisonController> registry{
      {"ommpc", "the on-manifold MPC of this library (configured by the mpc: section)",
       [](const QuadrotorSimConfig& cfg, const models::Quadrotor& model,
          const std::string& trajectory) { return makeOmmpcController(cfg, model, trajectory); }},
      {"ommpc-reference",
       "the on-manifold MPC linearized along the reference, the paper's linearization "
       "(mpc.linearize: reference)",
       [](const QuadrotorSimConfig& cfg, const models::Quadrotor& model,
          const std::string& trajectory) {
         QuadrotorSimConfig c = cfg;
         c.mpc.linearize = "reference";
         c.mpc.iterations = 1;
         return makeOmmpcController(c, model, trajectory, "ommpc-reference");
       }},
      {"ommpc-sqp",
       "the on-manifold MPC iterated about its plan: 3 SQP iterations per step with the line "
       "search (mpc.iterations when it is larger)",
       [](const QuadrotorSimConfig& cfg, const models::Quadrotor& model,
          const std::string& trajectory) {
         QuadrotorSimConfig c = cfg;
         c.mpc.iterations = std::max(c.mpc.iterations, kSqpIterations);
         c.mpc.linearize = "plan";
         return makeOmmpcController(c, model, trajectory, "ommpc-sqp");
       }},
      {"euler-mpc", "MPC on ZYX Euler angles (the paper's set-up)",
       [](const QuadrotorSimConfig& cfg, const models::Quadrotor&, const std::string& trajectory) {
         return makeEulerMpcLikePaper(cfg, trajectory);
       }},
      {"attitude-mpc", "linear MPC on an attitude-command model",
       [](const QuadrotorSimConfig&, const models::Quadrotor& model, const std::string&) {
         control::AttitudeMpcParams p;
         p.drag = model.drag();  // the rotor drag of the shared reference's model (mpc.drag)
         return control::makeAttitudeMpc(p);
       }},
      {"geometric", "Lee's geometric SE(3) controller at 400 Hz",
       [](const QuadrotorSimConfig&, const models::Quadrotor&, const std::string&) {
         return control::makeGeometricController();
       }},
  };
  return registry;
}

std::vector<std::string> comparisonControllers() {
  std::vector<std::string> names;
  for (const auto& e : comparisonRegistry()) names.push_back(e.name);
  return names;
}

namespace {
const ComparisonController& findController(const std::string& name) {
  for (const auto& e : comparisonRegistry())
    if (e.name == name) return e;
  std::string known;
  for (const auto& e : comparisonRegistry()) known += (known.empty() ? "" : ", ") + e.name;
  throw ConfigError("unknown controller '" + name + "'" +
                    ommpc::detail::didYouMean(name, comparisonControllers()) + " (known: " + known +
                    ")");
}
}  // namespace

std::vector<std::string> resolveComparisonControllers(const std::vector<std::string>& names) {
  if (names.empty()) return comparisonControllers();
  for (const auto& n : names) (void)findController(n);
  return names;
}

control::QuadrotorControllerPtr makeComparisonController(const std::string& name,
                                                         const QuadrotorSimConfig& cfg,
                                                         const models::Quadrotor& model,
                                                         const std::string& trajectory) {
  return findController(name).make(cfg, model, trajectory);
}

std::string comparisonJson(const ComparisonRow& r) {
  const QuadrotorSummary& s = r.summary;
  nlohmann::ordered_json o;
  o["controller"] = s.controller;
  o["trajectory"] = s.trajectory;
  o["pos_err_mean_m"] = s.posErrMean;
  o["pos_err_max_m"] = s.posErrMax;
  o["att_err_mean_deg"] = s.attErrMeanDeg;
  o["att_err_max_deg"] = s.attErrMaxDeg;
  o["failed"] = r.failed();
  o["step_us_median"] = s.stepUsMedian;
  o["step_us_p99"] = s.stepUsP99;
  o["sim_time_s"] = s.simTime;
  return o.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

std::string comparisonMarkdown(const std::vector<ComparisonRow>& rows, const std::string& plant,
                               std::uint64_t seed) {
  std::ostringstream o;
  o << "# ommpc comparison study\n\n"
    << "Every controller flies every trajectory on the same " << plant << " plant with seed "
    << seed
    << " (`ommpc compare`). Errors are sampled every 10 ms on the true state: position "
       "‖p − p^d‖, attitude the geodesic angle ‖Log(R^dᵀR)‖. *failed*: the run diverged "
       "(position error above sim.diverge_distance) or the controller reported that it cannot "
       "control (singularity, QP failure).\n\n"
    << "| controller | trajectory | pos. error mean / max (m) | att. error mean / max (°) | "
       "failed | control step median / p99 (µs) | flown (s) |\n"
    << "|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const auto& r : rows) {
    const QuadrotorSummary& s = r.summary;
    std::snprintf(
        buf, sizeof buf, "| %s | %s | %.4f / %.4f | %.2f / %.2f | %s | %.1f / %.1f | %.2f |\n",
        s.controller.c_str(), s.trajectory.c_str(), s.posErrMean, s.posErrMax, s.attErrMeanDeg,
        s.attErrMaxDeg, r.failed() ? "**yes**" : "no", s.stepUsMedian, s.stepUsP99, s.simTime);
    o << buf;
  }
  o << "\n";
  for (const auto& r : rows) {
    const QuadrotorSummary& s = r.summary;
    if (!r.failed()) continue;
    o << "* " << s.controller << " on " << s.trajectory << ": "
      << (s.diverged ? s.divergeReason : s.firstFailure)
      << (s.diverged && !s.firstFailure.empty()
              ? " (first reported failure: " + s.firstFailure + ")"
              : "")
      << "\n";
  }
  std::vector<std::string> stems;
  o << "\n";
  for (const auto& r : rows) {
    const std::string stem = r.stem.empty() ? io::safeFileStem(r.summary.trajectory) : r.stem;
    if (std::find(stems.begin(), stems.end(), stem) != stems.end()) continue;
    stems.push_back(stem);
    o << "## " << r.summary.trajectory << "\n\n![" << r.summary.trajectory << "](" << stem
      << ".png)\n\n";
  }
  return o.str();
}

ReferenceDemand referenceDemand(const reference::QuadrotorReference& ref, const std::string& base,
                                double scale) {
  ReferenceDemand d;
  d.trajectory = ref.trajectory().name();
  d.base = base;
  d.scale = scale;
  reference::QuadrotorReference::Point x;
  reference::QuadrotorReference::Input u;
  const int n = static_cast<int>(std::ceil(ref.duration() / 0.005));
  for (int k = 0; k <= n; ++k) {
    ref.sample(std::min(k * 0.005, ref.duration()), x, u);
    d.peakThrust = std::max(d.peakThrust, u[0]);
    d.peakRate = std::max(d.peakRate, u.tail<3>().cwiseAbs().maxCoeff());
  }
  return d;
}

std::string limitsMarkdown(const std::vector<ReferenceDemand>& demands,
                           const models::QuadrotorParams& limits,
                           const std::vector<ComparisonRow>& rows) {
  const auto fixed = detail::formatFixed;
  std::ostringstream md;
  md << "## Actuator limits\n\nEach trajectory flown faster by the time scale s (thrust grows "
        "with s², body rates with s); the vehicle's limits stay (a_T ≤ "
     << fixed(limits.thrustMax, 1) << " m/s², |ω_i| ≤ " << fixed(limits.rateMax, 1)
     << " rad/s in the MPCs; the plant's motors saturate on their own), the reference's limit "
        "check is off. What each scaled reference asks for:\n\n"
        "| trajectory | scale | peak a_T^d (m/s²) | of the limit | peak \\|ω^d_i\\| (rad/s) | of "
        "the limit |\n|---|---|---|---|---|---|\n";
  for (const auto& d : demands)
    md << "| " << d.base << " | " << fixed(d.scale, 2) << " | " << fixed(d.peakThrust, 1) << " | "
       << fixed(100.0 * d.peakThrust / limits.thrustMax, 0) << " % | " << fixed(d.peakRate, 1)
       << " | " << fixed(100.0 * d.peakRate / limits.rateMax, 0) << " % |\n";
  // mean / max position error per (trajectory, controller) and scale
  std::vector<double> scales;
  for (const auto& d : demands)
    if (std::find(scales.begin(), scales.end(), d.scale) == scales.end()) scales.push_back(d.scale);
  md << "\nMean / max position error (m) per scale (*F*: failed):\n\n| trajectory | controller |";
  for (double sc : scales) md << " s = " << fixed(sc, 2) << " |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < scales.size(); ++i) md << "---|";
  md << "\n";
  std::vector<std::pair<std::string, std::string>> keys;  // (base, controller) in report order
  const auto demandOf = [&](const std::string& traj) -> const ReferenceDemand* {
    for (const auto& d : demands)
      if (d.trajectory == traj) return &d;
    return nullptr;
  };
  for (const auto& r : rows) {
    const ReferenceDemand* d = demandOf(r.summary.trajectory);
    if (!d) continue;
    const std::pair<std::string, std::string> k{d->base, r.summary.controller};
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  }
  for (const auto& [base, ctrl] : keys) {
    md << "| " << base << " | " << ctrl << " |";
    for (double sc : scales) {
      const ComparisonRow* hit = nullptr;
      for (const auto& r : rows) {
        const ReferenceDemand* d = demandOf(r.summary.trajectory);
        if (d && d->base == base && d->scale == sc && r.summary.controller == ctrl) hit = &r;
      }
      if (!hit) {
        md << " |";
        continue;
      }
      md << " " << fixed(hit->summary.posErrMean, 3) << " / " << fixed(hit->summary.posErrMax, 3)
         << (hit->failed() ? " *F*" : "") << " |";
    }
    md << "\n";
  }
  return md.str();
}

}  // namespace ommpc::sim
