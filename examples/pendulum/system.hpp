#pragma once
// The system: a damped pointing device. Its direction q ∈ S² turns with the angular velocity
// ω ∈ R³ (q̇ = ω × q); the input is the angular acceleration, against a viscous damping c:
//   ω̇ = u − c ω.
// What f means on each primitive (docs/mpc.md): on S² the rotation-vector rate ω itself (not
// q̇), on R³ the derivative. So f(x, u) = (ω, u − c ω).
#include <ommpc/manifold/product.hpp>
#include <ommpc/manifold/rn.hpp>
#include <ommpc/manifold/s2.hpp>
#include <ommpc/mpc/instantiate.hpp>

struct PointingDevice {
  using State = ommpc::Product<ommpc::Named<"q", ommpc::S2>, ommpc::Named<"w", ommpc::R3>>;
  using Point = State::Point;
  using Input = Eigen::Vector3d;
  static constexpr int kInputDim = 3;

  double damping = 0.5;  // c, 1/s
  State M;

  const State& manifold() const { return M; }

  State::Flow flow(const Point& x, const Input& u) const {
    State::Flow f;
    f << x.get<"w">(), u - damping * x.get<"w">();
    return f;
  }

  // f(x ⊞ δx, u) for a generic scalar: the library differentiates it (automatic
  // differentiation) for the Jacobians. The state's boxplusT gives (q, ω) at x ⊞ δx.
  template <class T>
  Eigen::Matrix<T, 6, 1> flowLocal(const Point& x, const Eigen::Matrix<T, 5, 1>& dx,
                                   const Eigen::Matrix<T, 3, 1>& u) const {
    const auto [q, w] = M.boxplusT<T>(x, dx);
    Eigen::Matrix<T, 6, 1> f;
    f << w, u - T(damping) * w;
    return f;
  }
};

// The controller of this system is compiled once, in system.cpp.
OMMPC_DECLARE(PointingDevice);
