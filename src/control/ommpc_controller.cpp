#include "ommpc/control/ommpc_controller.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "ommpc/errors.hpp"

namespace ommpc::control {

namespace {

double checkedPeriod(double period, double dt) {
  if (period <= 0.0) return dt;
  if (!std::isfinite(period)) throw ConfigError("ommpc controller: control period is not finite");
  return period;
}

ControlOutput output(const qp::Status status, const char* message, int iterations,
                     const Eigen::Vector4d& u) {
  ControlOutput out;
  out.u = u;
  out.iterations = iterations;
  out.ok = status == qp::Status::Solved;
  if (!out.ok) out.failure = message;
  return out;
}

template <class Result>
void positionsOf(const Result& r, std::vector<Eigen::Vector3d>& out) {
  out.clear();
  for (const auto& x : r.predicted) out.push_back(x.template get<"p">());
}

}  // namespace

OmmpcController::OmmpcController(const models::Quadrotor& model, const Mpc::Settings& settings,
                                 double period, std::string name)
    : mpc_(model, settings), period_(checkedPeriod(period, settings.dt)), name_(std::move(name)) {}

ControlOutput OmmpcController::step(double t, const models::Quadrotor::Point& x,
                                    const reference::QuadrotorReference& ref) {
  const Mpc::Result& r = mpc_.step(x, t, ref);
  return output(r.status, r.message, r.iterations, r.u);
}

void OmmpcController::predictedPositions(std::vector<Eigen::Vector3d>& out) const {
  positionsOf(mpc_.lastResult(), out);
}

void OmmpcRateLoopController::predictedPositions(std::vector<Eigen::Vector3d>& out) const {
  positionsOf(mpc_.lastResult(), out);
}

OmmpcRateLoopController::OmmpcRateLoopController(const Model& model, const Mpc::Settings& settings,
                                                 double period, std::string name)
    : model_(model),
      mpc_(model, settings),
      period_(checkedPeriod(period, settings.dt)),
      name_(std::move(name)),
      predicted_(model.manifold().identity()) {}

void OmmpcRateLoopController::setCommandLatency(double seconds) {
  if (!(std::isfinite(seconds) && seconds >= 0.0))
    throw ConfigError("ommpc controller: command latency must be finite and >= 0");
  constexpr int cap = CommandHistory<Model::Input>::kCapacity - 4;
  if (seconds / period_ > cap)
    throw ConfigError("ommpc controller: latency / control period exceeds " + std::to_string(cap) +
                      " commands in flight");
  latency_ = seconds;
  issued_.setLatency(seconds);
}

void OmmpcRateLoopController::reset() {
  mpc_.reset();
  started_ = false;
}

void OmmpcRateLoopController::sampleReference(const Model& model,
                                              const reference::QuadrotorReference& ref, double t,
                                              Model::Point& xd, Model::Input& ud) {
  const reference::QuadrotorReference::Full F = ref.sampleFull(t);
  const double aDot = F.thrustRate;  // ȧ_T^d (with the reference model's drag)
  xd = Model::extend(F.x, F.u.tail<3>(), F.u[0]);
  ud = model.referenceCommand(F.u.tail<3>(), F.omegaDot, F.u[0], aDot);
}

void OmmpcRateLoopController::advanceLags(double t) {
  const Eigen::Vector3d tauW = model_.lag().rateTimeConstants();
  const double tauT = model_.lag().tauThrust;
  issued_.forEachSegment(lagTime_, t, [&](const Model::Input& u, double h) {
    w_ = u.tail<3>() +
         (w_ - u.tail<3>()).cwiseProduct((-h * tauW.cwiseInverse()).array().exp().matrix());
    a_ = u[0] + (a_ - u[0]) * std::exp(-h / tauT);
  });
  lagTime_ = std::max(lagTime_, t);
  issued_.dropBefore(lagTime_);
}

ControlOutput OmmpcRateLoopController::step(double t, const models::Quadrotor::Point& x,
                                            const reference::QuadrotorReference& ref) {
  if (!started_) {
    // the loop starts on the reference: the lags in steady state for its input at t
    Model::Point xd;
    Model::Input ud;
    sampleReference(model_, ref, t, xd, ud);
    w_ = xd.get<"w">();
    a_ = xd.get<"a">()[0];
    issued_.reset(Model::Input(a_, w_.x(), w_.y(), w_.z()));
    lagTime_ = t;
    started_ = true;
  }
  advanceLags(t);
  // the full state at t, predicted to t + L through the commands in flight (midpoint steps of at
  // most 2.5 ms, cut where a command takes over)
  Model::Point z = Model::extend(x, w_, a_);
  const double tL = t + latency_;
  issued_.forEachSegment(t, tL, [&](const Model::Input& u, double span) {
    const int sub = std::max(1, static_cast<int>(std::ceil(span / 0.0025 - 1e-9)));
    const double h = span / sub;
    for (int j = 0; j < sub; ++j) z = discreteStep(model_, z, u, h, Discretization::Midpoint);
  });
  predicted_ = z;
  const Mpc::Result& r = mpc_.step(z, tL, [&](double tk, Model::Point& xd, Model::Input& ud) {
    sampleReference(model_, ref, tk, xd, ud);
  });
  issued_.push(t, r.u);
  return output(r.status, r.message, r.iterations, r.u);
}

}  // namespace ommpc::control
