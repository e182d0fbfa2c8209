#pragma once
/// \file constraints.hpp
/// Stage constraints of the on-manifold MPC: nonlinear rows h(x, u) ≤ 0 on the state manifold,
/// linearized each step about the predicted trajectory and handed to the QP as rows
/// C δx + D δu ≤ d (qp/ocp_qp.hpp).
///
/// A constraint supplies, for each of its rows j and any point (x, u), the value h_j(x, u) and
/// its Jacobians in the manifold's local coordinates,
///     H_x = ∂h_j(x ⊞ ε, u)/∂ε |_{ε=0}   (1×n),      H_u = ∂h_j(x, u + η)/∂η |_{η=0}   (1×m).
/// The MPC evaluates them at the linearization point of stage k, x̄_k (the previous plan's
/// predicted state shifted by the elapsed time, or the reference x^d_k when there is no plan)
/// and ū_k (the plan's input, or u^d_k), and writes in the QP's error coordinates
/// x = x^d_k ⊞ δx, u = u^d_k + δu, with δ̄ = x̄_k ⊟ x^d_k and J = ∂((x^d_k ⊞ δ) ⊟ x̄_k)/∂δ at δ̄
/// (the ⊞ Jacobian of the manifold):
///     H_x J δx + H_u δu ≤ −h_j(x̄_k, ū_k) + H_x J δ̄ + H_u (ū_k − u^d_k).
/// A state-only constraint (usesInput() false) applies at stages k = 1..N (x_0 is measured, not
/// planned); one that uses the input at k = 0..N−1.
///
/// Soft rows. With l1 > 0 or l2 > 0 a row is soft: its violation s ≥ 0 costs l1 s + ½ l2 s²
/// (per stage, in the QP's cost units: the MPC's cost is Σ δxᵀQδx + δuᵀRδu). An l1 above the
/// row's optimal multiplier makes the penalty exact (s = 0 whenever the hard problem is
/// feasible). Robot constraints are usually soft with a large l1: a gust, a model error or a
/// linearization that moved can make a hard state constraint infeasible at stage 1, and the
/// MPC would then have to give up (status Infeasible, safe command) where a soft one plans the
/// least violation.
///
/// Real time: evaluate() is called from step() and must not allocate.
#include <Eigen/Core>
#include <memory>
#include <string>

#include "ommpc/system/system.hpp"

namespace ommpc {

template <System S>
class StageConstraint {
 public:
  using Point = typename S::State::Point;
  using Input = typename S::Input;
  static constexpr int n = S::State::kDim;
  static constexpr int m = S::kInputDim;
  using RowX = Eigen::Matrix<double, 1, n>;
  using RowU = Eigen::Matrix<double, 1, m>;

  /// What a row may depend on besides (x, u): the stage, its time and the reference there.
  struct Stage {
    int k = 0;
    double t = 0.0;
    const Point* xd = nullptr;  ///< x^d_k
    const Input* ud = nullptr;  ///< u^d_k
  };

  virtual ~StageConstraint() = default;
  /// Number of rows (fixed for the constraint's lifetime; read once at setup).
  virtual int rows() const = 0;
  /// A short name for messages and reports ("tilt", "keep-out cylinder 1").
  virtual std::string name() const = 0;
  /// True when a row depends on u (then it applies at k = 0..N−1, else at k = 1..N).
  virtual bool usesInput() const { return false; }
  /// Row j (0 ≤ j < rows()) at (x, u): returns h_j and writes H_x and H_u (both written).
  virtual double evaluate(int j, const S& system, const Point& x, const Input& u,
                          const Stage& stage, RowX& Hx, RowU& Hu) const = 0;

  /// Soft-row weights (both 0: hard), per stage, finite and ≥ 0.
  double l1 = 0.0;
  double l2 = 0.0;
  bool soft() const { return l1 > 0.0 || l2 > 0.0; }
};

template <System S>
using StageConstraintPtr = std::shared_ptr<const StageConstraint<S>>;

}  // namespace ommpc
