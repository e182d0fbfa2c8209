#pragma once
/// \file
/// The on-manifold MPC as a control::QuadrotorController (name "ommpc"), in two prediction
/// models:
///  * OmmpcController: OnManifoldMpc on R³ × R³ × SO(3) (the paper's kinematic model, commands
///    applied at once), the reference window sampled from the flatness reference;
///  * OmmpcRateLoopController: OnManifoldMpc on R³ × R³ × SO(3) × R³ × R (models::
///    QuadrotorRateLoop), which plans through the rate-loop and thrust lags. Its lag states
///    (ω, a_T) are the model's response to the commands it issued (an open-loop observer of the
///    inner loop), and it predicts its full state over the command latency itself.
/// Both run at a control period of their own (`period`, e.g. 2.5 ms) while the prediction keeps
/// its step Δt and horizon N; the window is sampled at t + kΔt from the current time and the
/// warm start is shifted by the elapsed fraction of a stage (OnManifoldMpc::step).
#include "ommpc/control/command_history.hpp"
#include "ommpc/control/quadrotor_controller.hpp"
#include "ommpc/models/instances.hpp"
#include "ommpc/models/quadrotor_rate_loop.hpp"

namespace ommpc::control {

class OmmpcController final : public QuadrotorController {
 public:
  using Mpc = OnManifoldMpc<models::Quadrotor>;
  /// period ≤ 0: the prediction step Δt (the paper: one solve per stage).
  OmmpcController(const models::Quadrotor& model, const Mpc::Settings& settings,
                  double period = 0.0, std::string name = "ommpc");
  std::string name() const override { return name_; }
  double period() const override { return period_; }
  ControlOutput step(double t, const models::Quadrotor::Point& x,
                     const reference::QuadrotorReference& ref) override;
  void reset() override { mpc_.reset(); }
  void predictedPositions(std::vector<Eigen::Vector3d>& out) const override;
  const Mpc& mpc() const { return mpc_; }

 private:
  Mpc mpc_;
  double period_;
  std::string name_;
};

class OmmpcRateLoopController final : public QuadrotorController {
 public:
  using Model = models::QuadrotorRateLoop;
  using Mpc = OnManifoldMpc<Model>;
  OmmpcRateLoopController(const Model& model, const Mpc::Settings& settings, double period = 0.0,
                          std::string name = "ommpc");
  std::string name() const override { return name_; }
  double period() const override { return period_; }
  ControlOutput step(double t, const models::Quadrotor::Point& x,
                     const reference::QuadrotorReference& ref) override;
  void reset() override;
  bool compensatesLatency() const override { return true; }
  void setCommandLatency(double seconds) override;
  void predictedPositions(std::vector<Eigen::Vector3d>& out) const override;
  const Mpc& mpc() const { return mpc_; }
  /// The lag states (ω̂, â_T) at the last measurement time and the full state predicted to the
  /// time the command acts.
  const Model::Point& lastPrediction() const { return predicted_; }

  /// The reference of the full state at t: (p, v, R, ω^d, a_T^d) and the command that makes the
  /// lags follow it, (a_T^d + τ_T ȧ_T^d, ω^d + τ_ω ω̇^d) (ȧ_T^d = ẑ·p⃛ from the jerk).
  static void sampleReference(const Model& model, const reference::QuadrotorReference& ref,
                              double t, Model::Point& xd, Model::Input& ud);

 private:
  // The lag states carried from lagTime_ to t under the commands acting in between.
  void advanceLags(double t);

  Model model_;
  Mpc mpc_;
  double period_;
  std::string name_;
  double latency_ = 0.0;
  Eigen::Vector3d w_ = Eigen::Vector3d::Zero();
  double a_ = 0.0;
  double lagTime_ = 0.0;
  bool started_ = false;
  CommandHistory<Model::Input> issued_;  // what acts when, from lagTime_ on
  Model::Point predicted_;
};

}  // namespace ommpc::control
