#include "ommpc/sim/recovery.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>
#include <thread>

#include "../util/text.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/flatness.hpp"
#include "ommpc/reference/library.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/compare.hpp"

namespace ommpc::sim {

namespace {

using detail::formatNumber;
const auto fixed = detail::formatFixed;

// A point uniform in the ball of radius r.
Eigen::Vector3d inBall(std::mt19937_64& rng, double r) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Vector3d d(g(rng), g(rng), g(rng));
  const double n = d.norm();
  if (!(n > 0.0)) return Eigen::Vector3d::Zero();
  return d / n * r * std::cbrt(u(rng));
}

// The configuration a recovery controller flies with: the floor as an MPC state constraint.
QuadrotorSimConfig trialConfig(const QuadrotorSimConfig& cfg) {
  QuadrotorSimConfig c = cfg;
  if (!c.mpc.constraints.hasFloor) {
    c.mpc.constraints.hasFloor = true;
    c.mpc.constraints.floor = 0.0;
  }
  // the start is up to offset + a few metres of coasting from the target: not a divergence
  c.divergeDistance = std::max(c.divergeDistance, 20.0);
  c.settle = 0.0;
  return c;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, i == 0 ? 0 : i - 1)];
}

}  // namespace

void RecoveryOptions::validate() const {
  const auto need = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("recovery: " + what);
  };
  need(trials >= 1 && trials <= 1000000, "trials must be in [1, 1000000]");
  need(std::isfinite(duration) && duration > 0.0 && duration <= 60.0,
       "duration must be in (0, 60] s");
  need(std::isfinite(altitude) && altitude > 0.0 && altitude <= 100.0,
       "altitude must be in (0, 100] m");
  need(std::isfinite(offset) && offset >= 0.0 && offset < altitude,
       "offset must be >= 0 and below the altitude (the target above the floor)");
  need(std::isfinite(speed) && speed >= 0.0 && speed <= 30.0, "speed must be in [0, 30] m/s");
  need(std::isfinite(rate) && rate >= 0.0 && rate <= 30.0, "rate must be in [0, 30] rad/s");
  need(invertedEvery >= 1, "invertedEvery must be >= 1");
  need(std::isfinite(positionTolerance) && positionTolerance > 0.0,
       "positionTolerance must be positive");
  need(std::isfinite(speedTolerance) && speedTolerance > 0.0, "speedTolerance must be positive");
}

RecoveryStart recoveryStart(const RecoveryOptions& o, int trial) {
  std::seed_seq seq{static_cast<std::uint32_t>(o.seed), static_cast<std::uint32_t>(o.seed >> 32),
                    static_cast<std::uint32_t>(trial), 0x7265636fu};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> g;
  RecoveryStart s;
  s.inverted = trial % o.invertedEvery == 0;
  if (s.inverted) {
    const double a = 2.0 * std::numbers::pi * std::uniform_real_distribution<double>(0, 1)(rng);
    s.state.R = Rotation::exp(std::numbers::pi * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
  } else {
    Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));  // uniform on SO(3) once normalized
    s.state.R = Rotation::fromQuaternion(q.normalized());
  }
  s.state.p = Eigen::Vector3d(0.0, 0.0, o.altitude);
  s.state.v = inBall(rng, o.speed);
  s.state.omega = inBall(rng, o.rate);
  s.target = s.state.p + inBall(rng, o.offset);
  return s;
}

std::vector<std::string> recoveryControllers() {
  return comparisonControllers();
}

RecoveryTrial runRecoveryTrial(const QuadrotorSimConfig& cfg0, const std::string& controller,
                               const RecoveryOptions& o, int trial,
                               std::vector<QuadrotorLogRow>* logOut) {
  o.validate();
  if (cfg0.plant != PlantMode::Realistic)
    throw ConfigError(
        "recovery: the study needs the realistic plant (the ideal plant has no body-rate state "
        "to start from)");
  const QuadrotorSimConfig cfg = trialConfig(cfg0);
  const RecoveryStart start = recoveryStart(o, trial);
  const models::Quadrotor model = vehicleModel(cfg);
  reference::Hover::Params hp;
  hp.position = start.target;
  hp.duration = o.duration;
  const auto traj = std::make_shared<const reference::Hover>(hp);
  const reference::QuadrotorReference ref(traj, model);
  const auto ctrl = makeComparisonController(controller, cfg, model, traj->name());
  PlantState s0 = start.state;
  const double hoverThrust = cfg.plantParams.mass * cfg.plantParams.gravity / 4.0;
  s0.motorThrust = Eigen::Vector4d::Constant(hoverThrust);
  std::vector<QuadrotorLogRow> local;
  std::vector<QuadrotorLogRow>& log = logOut ? *logOut : local;
  log.clear();
  const QuadrotorSummary sum = runQuadrotorClosedLoop(cfg, ref, *ctrl, &log, {}, &s0);

  RecoveryTrial r;
  r.trial = trial;
  r.inverted = start.inverted;
  r.diverged = sum.diverged;
  r.solverFailures = sum.solverFailures;
  double zMin = start.state.p.z();
  for (const auto& row : log) zMin = std::min(zMin, row.p.z());
  r.altitudeLost = std::max(0.0, start.state.p.z() - zMin);
  r.floorViolated = zMin < 0.0;
  // the first sample from which the vehicle stays within both tolerances
  int from = -1;
  for (int i = static_cast<int>(log.size()) - 1; i >= 0; --i) {
    const auto& row = log[i];
    if ((row.p - start.target).norm() > o.positionTolerance || row.v.norm() > o.speedTolerance)
      break;
    from = i;
  }
  const bool ran = !log.empty() && log.back().t >= o.duration - 2 * kMetricPeriod;
  if (from >= 0 && ran) r.recoveryTime = log[from].t;
  if (r.diverged) {
    r.reason = "diverged: " + sum.divergeReason;
  } else if (r.floorViolated) {
    r.reason = "below the floor: z = " + formatNumber(zMin) + " m";
  } else if (r.recoveryTime < 0.0) {
    const auto& last = log.back();
    r.reason = "not at hover after " + formatNumber(o.duration) + " s: position error " +
               formatNumber((last.p - start.target).norm()) + " m, speed " +
               formatNumber(last.v.norm()) + " m/s";
  }
  r.success = r.reason.empty();
  return r;
}

RecoverySummary summarizeRecovery(const std::string& controller,
                                  const std::vector<RecoveryTrial>& trials) {
  RecoverySummary s;
  s.controller = controller;
  std::vector<double> times;
  for (const auto& t : trials) {
    ++s.trials;
    s.successes += t.success;
    s.inverted += t.inverted;
    s.invertedSuccesses += t.inverted && t.success;
    s.floorViolations += t.floorViolated;
    s.diverged += t.diverged;
    s.solverFailureTrials += t.solverFailures > 0;
    s.altitudeLostMax = std::max(s.altitudeLostMax, t.altitudeLost);
    if (t.success) times.push_back(t.recoveryTime);
  }
  s.timeMedian = percentile(times, 0.5);
  s.timeP95 = percentile(times, 0.95);
  return s;
}

std::vector<RecoverySummary> runRecoveryStudy(const QuadrotorSimConfig& cfg,
                                              const std::vector<std::string>& controllers,
                                              const RecoveryOptions& o,
                                              std::vector<std::vector<RecoveryTrial>>* trialsOut,
                                              const std::function<void(int, int)>& progress,
                                              int threads) {
  o.validate();
  const std::vector<std::string> known = recoveryControllers();
  for (const auto& c : controllers)
    if (std::find(known.begin(), known.end(), c) == known.end())
      throw ConfigError("recovery: unknown controller '" + c + "'" +
                        ommpc::detail::didYouMean(c, known) +
                        " (known: " + reference::joinNames(known) + ")");
  const int nc = static_cast<int>(controllers.size());
  const int total = nc * o.trials;
  std::vector<std::vector<RecoveryTrial>> results(nc, std::vector<RecoveryTrial>(o.trials));
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, total);
  std::atomic<int> next{0}, done{0}, running{threads};
  std::mutex errMutex;
  std::string error;
  const auto work = [&] {
    for (int job = next++; job < total; job = next++) {
      try {
        const int c = job / o.trials, t = job % o.trials;
        results[c][t] = runRecoveryTrial(cfg, controllers[c], o, t);
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(errMutex);
        if (error.empty()) error = e.what();
        next = total;  // every worker stops at its next job
      }
      ++done;
    }
    --running;
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(work);
  if (progress) {
    while (running > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      progress(std::min<int>(done, total), total);
    }
  }
  for (auto& th : pool) th.join();
  if (!error.empty()) throw Error("recovery: " + error);
  std::vector<RecoverySummary> rows;
  for (int c = 0; c < nc; ++c) rows.push_back(summarizeRecovery(controllers[c], results[c]));
  if (trialsOut) *trialsOut = std::move(results);
  return rows;
}

std::string recoveryMarkdown(const std::vector<RecoverySummary>& rows, const RecoveryOptions& o,
                             const QuadrotorSimConfig& cfg) {
  std::ostringstream md;
  md << "| controller | success | inverted starts | time to recover median / p95 (s) | "
        "altitude lost max (m) | below floor | diverged | trials with solver failures |\n"
        "|---|---|---|---|---|---|---|---|\n";
  const auto time = [](double t) { return t < 0.0 ? std::string("–") : fixed(t, 2); };
  for (const auto& r : rows) {
    md << "| " << r.controller << " | " << fixed(100.0 * r.successRate(), 1) << " % ("
       << r.successes << "/" << r.trials << ") | " << r.invertedSuccesses << "/" << r.inverted
       << " | " << time(r.timeMedian) << " / " << time(r.timeP95) << " | "
       << fixed(r.altitudeLostMax, 2) << " | " << r.floorViolations << " | " << r.diverged << " | "
       << r.solverFailureTrials << " |\n";
  }
  md << "\n"
     << o.trials << " trials, seed " << o.seed << " (plant noise seed " << cfg.seed << ", "
     << toString(cfg.plant) << " plant): start " << formatNumber(o.altitude)
     << " m above the floor, attitude uniform on SO(3) (every " << o.invertedEvery
     << "th exactly inverted), body rate up to " << formatNumber(o.rate) << " rad/s, speed up to "
     << formatNumber(o.speed) << " m/s, target within " << formatNumber(o.offset)
     << " m; success: within " << formatNumber(o.positionTolerance) << " m and "
     << formatNumber(o.speedTolerance) << " m/s of hover at the end of " << formatNumber(o.duration)
     << " s, never below the floor.\n";
  return md.str();
}

std::string recoveryJson(const RecoverySummary& s) {
  nlohmann::ordered_json j = {{"controller", s.controller},
                              {"trials", s.trials},
                              {"successes", s.successes},
                              {"success_rate", s.successRate()},
                              {"inverted", s.inverted},
                              {"inverted_successes", s.invertedSuccesses},
                              {"time_median_s", s.timeMedian},
                              {"time_p95_s", s.timeP95},
                              {"altitude_lost_max_m", s.altitudeLostMax},
                              {"floor_violations", s.floorViolations},
                              {"diverged", s.diverged},
                              {"solver_failure_trials", s.solverFailureTrials}};
  return j.dump();
}

}  // namespace ommpc::sim
