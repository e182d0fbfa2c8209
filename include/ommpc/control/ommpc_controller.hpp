#pragma once
/// \file
/// The on-manifold MPC as a control::QuadrotorController (name "ommpc"): OnManifoldMpc on
/// R³ × R³ × SO(3) with the reference window sampled from the flatness reference.
#include "ommpc/control/quadrotor_controller.hpp"
#include "ommpc/mpc/controller.hpp"

namespace ommpc::control {

class OmmpcController final : public QuadrotorController {
 public:
  using Mpc = OnManifoldMpc<models::Quadrotor>;
  OmmpcController(const models::Quadrotor& model, const Mpc::Settings& settings)
      : mpc_(model, settings) {}
  std::string name() const override { return "ommpc"; }
  double period() const override { return mpc_.settings().dt; }
  ControlOutput step(double t, const models::Quadrotor::Point& x,
                     const reference::QuadrotorReference& ref) override {
    const Mpc::Result& r = mpc_.step(x, t, ref);
    ControlOutput out;
    out.u = r.u;
    out.iterations = r.iterations;
    out.ok = r.status == qp::Status::Solved;
    if (!out.ok) out.failure = r.message;
    return out;
  }
  void reset() override { mpc_.reset(); }
  const Mpc& mpc() const { return mpc_; }

 private:
  Mpc mpc_;
};

}  // namespace ommpc::control
