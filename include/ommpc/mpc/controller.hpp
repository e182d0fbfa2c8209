#pragma once
/// \file controller.hpp
/// `OnManifoldMpc<System>`: the on-manifold MPC of paper Secs. III–IV.
///
/// Each step: linearize the error system along the reference window (linearize.hpp), load the
/// OCP-QP of eq. (13) — δx_0 = x ⊟ x^d_0, cost Σ δxᵀQδx + δuᵀRδu + δx_NᵀPδx_N, bounds
/// u_min − u^d_k ≤ δu_k ≤ u_max − u^d_k — solve it with the structured solver (warm-started from
/// the previous step's solution shifted by one stage), and return u_0 = u^d_0 + δu_0 together
/// with the predicted states x^d_k ⊞ δx_k, the solver status and per-phase timing.
///
/// Errors. Settings are validated at construction (ConfigError): N in [1, maxHorizon], Δt > 0
/// finite, Q, R, P symmetric positive definite, bounds u_min ≤ u_max without NaN where a lower
/// bound may be −inf (none) but not +inf and an upper bound +inf but not −inf, and the solver
/// settings (qp::SolverSettings::validate). A measured state or reference that is not finite or
/// not on the manifold throws (NonFiniteError / NotOnManifoldError / DomainError): it is an
/// error, not a command; so does a reference the model cannot propagate (a flow whose step
/// overflows: NonFiniteError from ⊕).
///
/// Safe command. When the QP is not solved (status other than Solved) the result has
/// `fallback = true` and the command is the previous successful plan's input at the elapsed time
/// (u_1 of the last solved step when one step Δt has passed, interpolated between stages when the
/// control period is a fraction of Δt), clipped to [u_min, u_max]; when there is no previous
/// plan, u^d_0 clipped to the bounds (and, should that not be finite, 0 clipped to the bounds).
/// A solve is only accepted when the solver's final check passed (finite KKT point) and the plan
/// and the predicted states x^d_k ⊞ δx_k are finite; a state so far from the reference that the
/// prediction is not representable (e.g. 1e200 m away without input bounds) gives status
/// NumericalFailure and the safe command, not Solved. The command is always finite and within
/// [u_min, u_max].
///
/// Constraints. Besides the input box, Settings::constraints holds stage constraints h(x, u) ≤ 0
/// on the manifold (constraints.hpp), linearized each step about the previous plan shifted by the
/// elapsed time (the reference when there is none) and solved as QP rows; soft ones carry their
/// L1/L2 weights. Settings::uRateMax bounds the input rate: the command differs from the previous
/// command by at most uRateMax·T (T the time since that command: the shift of the window times
/// Δt), exactly, on every applied command (the safe command included); the predicted inputs obey
/// the relaxation |u_k − u_prev| ≤ uRateMax·(T + kΔt), a box per stage, not the exact
/// |u_k − u_{k−1}| ≤ uRateMax·Δt (which couples stages; see docs/constraints.md).
///
/// Real time. All buffers are allocated at construction; `step` does not touch the heap (a test
/// counts allocations).
#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "ommpc/errors.hpp"
#include "ommpc/mpc/constraints.hpp"
#include "ommpc/mpc/linearize.hpp"
#include "ommpc/qp/solver.hpp"

namespace ommpc {

/// Where the error system is linearized (docs/constraints.md).
///  * `Reference`: along the reference window, x = x^d_k ⊞ δx (the paper, eqs. 8–13).
///  * `Plan`: along the previous plan shifted by the elapsed time and rolled out through the
///    model from the measured state, x̄_0 = x, x̄_{k+1} = x̄_k ⊕ Δt f̄(x̄_k, ū_k), with
///    x = x̄_k ⊞ ε_k, u = ū_k + η_k and the cost ‖(x̄_k ⊞ ε_k) ⊟ x^d_k‖²_Q linearized by
///    Gauss–Newton: e_k + T_k ε_k with e_k = x̄_k ⊟ x^d_k, T_k = ∂((x̄_k ⊞ ε) ⊟ x^d_k)/∂ε
///    (one real-time iteration per step, or up to Settings::sqp.maxIterations: SQP, below).
///    Exact at the plan rather than at the reference: what
///    constraints need once the vehicle leaves the reference (a tilt cone the reference
///    exceeds), where dynamics linearized at the reference and rows linearized at the plan
///    disagree and the QP exploits the disagreement. Falls back to `Reference` for a step with
///    no plan (the first, or after a failed solve).
enum class LinearizeAbout { Reference, Plan };

/// The iterated linearization of LinearizeAbout::Plan (Gauss–Newton SQP on the manifold,
/// docs/mpc.md). Each iteration solves the QP about the current iterate (x̄, ū), then steps
/// ū ← ū + α η and rolls the model out from the measured state, x̄_0 = x,
/// x̄_{k+1} = x̄_k ⊕ Δt f̄(x̄_k, ū_k): every iterate is a trajectory of the model, on the
/// manifold. α comes from a backtracking line search (α = 1, ½, …, 1/32; Armijo) on the merit
///   φ(x̄, ū) = Σ_k ‖x̄_k ⊟ x^d_k‖²_{Q_k} + Σ_k ‖ū_k − u^d_k‖²_{R_k}
///             + Σ_rows [hard: μ·max(0, h); soft: l1·s + ½·l2·s², s = max(0, h)],
/// μ = max(meritPenalty, 2·max λ_g over the hard rows), the exact L1 penalty, non-decreasing
/// within a step. No acceptable α: the iterate stays and the iterations stop. The first
/// iteration of a step without a plan (the first step, after a failed solve, or when the
/// shifted plan's rollout overflows) is linearized along the reference and takes the full step.
struct SqpSettings {
  /// QP solves per control step: 1 is the real-time iteration (warm-started from the previous
  /// plan shifted by the elapsed time), K > 1 iterates until converged.
  int maxIterations = 1;
  /// Seconds per step (+inf: none): no further iteration starts when the time used so far plus
  /// the last iteration's time (the estimate of the next) exceeds it. The first QP and its step
  /// always run.
  double timeBudget = std::numeric_limits<double>::infinity();
  bool lineSearch = true;  ///< false: full steps (α = 1, halved only where the rollout overflows)
  /// Converged when α·max(|η|∞, |ε|∞) of a step is at most this (no further QP).
  double tolerance = 1e-6;
  double meritPenalty = 1e3;  ///< the floor of μ, the L1 weight of hard-row violation
};

template <System S>
class OnManifoldMpc {
 public:
  using State = typename S::State;
  using Point = typename State::Point;
  using Input = typename S::Input;
  static constexpr int n = State::kDim;
  static constexpr int m = S::kInputDim;
  static_assert(n != Eigen::Dynamic && m != Eigen::Dynamic,
                "OnManifoldMpc needs compile-time state and input dimensions");
  static_assert(checkSystemHooks<S>());
  using MatXX = Eigen::Matrix<double, n, n>;
  using MatUU = Eigen::Matrix<double, m, m>;
  using VecX = Eigen::Matrix<double, n, 1>;
  using Qp = qp::OcpQp<n, m>;
  using QpSolution = qp::Solution<n, m>;

  /// The default of Settings::maxHorizon.
  static constexpr int kDefaultMaxHorizon = 10000;

  struct Settings {
    int horizon = 8;  ///< N, 1 ≤ N ≤ maxHorizon
    /// Upper limit on N, checked before anything is allocated: memory and construction time grow
    /// linearly in N (a few kB per stage). Raise it for longer horizons.
    int maxHorizon = kDefaultMaxHorizon;
    double dt = 0.01;             ///< Δt, s
    MatXX Q = MatXX::Identity();  ///< stage weight on δx (positive definite)
    MatUU R = MatUU::Identity();  ///< stage weight on δu (positive definite)
    MatXX P = MatXX::Identity();  ///< terminal weight (positive definite)
    Input uMin = Input::Constant(-qp::kInf);
    Input uMax = Input::Constant(qp::kInf);
    DefectHandling defect = DefectHandling::Exact;
    JacobianMethod jacobians = JacobianMethod::Best;
    /// The discrete model of the prediction: the paper's x ⊕ Δt f (Euler) or the second-order
    /// midpoint rule on the manifold (system.hpp).
    Discretization discretization = Discretization::Euler;
    LinearizeAbout linearizeAbout = LinearizeAbout::Reference;
    /// Stage constraints h(x, u) ≤ 0 (constraints.hpp); none by default.
    std::vector<StageConstraintPtr<S>> constraints{};
    /// Input-rate limit per input, units per second (+inf: none): |u − u_prev| ≤ uRateMax·T on
    /// the command (see above).
    Input uRateMax = Input::Constant(qp::kInf);
    qp::SolverSettings solver{};
    bool warmStart = true;
    SqpSettings sqp{};      ///< iterations of LinearizeAbout::Plan
    void validate() const;  ///< throws ConfigError
  };

  struct Timing {
    std::int64_t linearizeNs = 0, buildNs = 0, solveNs = 0, totalNs = 0;
  };

  struct Result {
    Input u = Input::Zero();  ///< the command u_0 = u^d_0 + δu_0 (or the safe command)
    qp::Status status = qp::Status::InvalidInput;
    const char* message = "no step yet";
    bool fallback = false;  ///< true when u is the safe command
    int iterations = 0;     ///< QP solver iterations, summed over the SQP iterations
    int sqpIterations = 0;  ///< QP solves this step (1 about the reference)
    /// The merit φ of the iterates of LinearizeAbout::Plan (sqp.maxIterations + 1 slots,
    /// meritCount set): when the step starts from the shifted plan, first that plan's rollout
    /// (NaN when lineSearch is off), else first the iterate after the step from the reference;
    /// then the iterate after each step. Each value is taken with the μ of its own iteration
    /// (μ may rise with the hard rows' multipliers: monotone only at a fixed μ).
    std::vector<double> merit;
    int meritCount = 0;
    Timing timing;
    std::vector<Point> predicted;  ///< x^d_k ⊞ δx_k, k = 0..N (x^d_k after a failed solve)
    std::vector<Input> plan;       ///< u^d_k + δu_k, k = 0..N−1 (u^d_k after a failed solve)
  };

  OnManifoldMpc(S system, const Settings& settings);

  const S& system() const { return sys_; }
  const Settings& settings() const { return set_; }
  /// The Jacobian method in use: Settings::jacobians, or what Best picked for S (analytic,
  /// autodiff or numeric; see system/jacobians.hpp).
  JacobianMethod jacobianMethod() const {
    return set_.jacobians == JacobianMethod::Best ? bestJacobianMethod<S>() : set_.jacobians;
  }
  int horizon() const { return set_.horizon; }

  /// Time-varying weights: stage k (0 ≤ k < N).
  void setStageWeights(int k, const MatXX& Q, const MatUU& R) {
    if (k < 0 || k >= set_.horizon) throw ConfigError("setStageWeights: stage index out of range");
    requirePositiveDefinite(Q, "Q");
    requirePositiveDefinite(R, "R");
    Wq_[k] = Q;
    Wr_[k] = R;
    updateStructure();
  }
  void setTerminalWeight(const MatXX& P) {
    requirePositiveDefinite(P, "P");
    Wq_[set_.horizon] = P;
    updateStructure();
  }
  /// Forget the warm start, the previous plan and the previous command.
  void reset() {
    solver_.coldStart();
    havePlan_ = false;
    haveT0_ = false;
    haveLastU_ = false;
  }
  /// The command applied before the next step (what the input-rate limit is measured from);
  /// the controller records its own commands, so this is only needed to seed the first step.
  void setPreviousInput(const Input& u) {
    detail::requireFinite(u, "OnManifoldMpc::setPreviousInput");
    lastU_ = u.cwiseMax(set_.uMin).cwiseMin(set_.uMax);
    haveLastU_ = true;
  }
  /// Number of QP rows the stage constraints give one stage (their sum).
  int constraintRows() const { return rowsPerStage_; }

  /// One control step with a reference window: N + 1 states and at least N inputs.
  const Result& step(const Point& x, std::span<const Point> xd, std::span<const Input> ud) {
    const int N = set_.horizon;
    if (static_cast<int>(xd.size()) < N + 1 || static_cast<int>(ud.size()) < N) {
      throw ConfigError("OnManifoldMpc::step: the reference window needs N + 1 = " +
                        std::to_string(N + 1) + " states and N = " + std::to_string(N) + " inputs");
    }
    return solveWindow(x, xd.data(), ud.data(), 1.0, 0.0);
  }

  /// One control step with a reference given as a callable ref(t, Point& xd, Input& ud),
  /// sampled at t0 + kΔt, k = 0..N. The control period may differ from Δt (a controller at
  /// 400 Hz predicting with Δt = 10 ms): the warm start and the safe command are the previous
  /// plan shifted by the elapsed time (t0 − t0_prev)/Δt stages, a fraction of a stage included.
  template <class F>
  requires std::invocable<F&, double, Point&, Input&>
  const Result& step(const Point& x, double t0, F&& ref) {
    for (int k = 0; k <= set_.horizon; ++k) ref(t0 + k * set_.dt, xdBuf_[k], udBuf_[k]);
    const double shift = haveT0_ ? (t0 - lastT0_) / set_.dt : 1.0;
    lastT0_ = t0;
    haveT0_ = std::isfinite(t0);
    return solveWindow(x, xdBuf_.data(), udBuf_.data(), shift, t0);
  }

  /// The last plan's input at `stages` stages from its start (linear between stages, clamped
  /// to [0, N − 1]): what the safe command and the warm start use.
  Input planAt(double stages) const {
    const int N = set_.horizon;
    const double s = std::isfinite(stages) ? std::clamp(stages, 0.0, N - 1.0) : 0.0;
    const int j = std::min(static_cast<int>(s), N - 1);
    const int j1 = std::min(j + 1, N - 1);
    const double a = s - j;
    return (1.0 - a) * res_.plan[j] + a * res_.plan[j1];
  }
  /// The last plan's predicted state at `stages` stages from its start (geodesic between
  /// stages, clamped to [0, N]).
  Point predictedAt(double stages) const {
    const int N = set_.horizon;
    const double s = std::isfinite(stages) ? std::clamp(stages, 0.0, double(N)) : 0.0;
    const int j = std::min(static_cast<int>(s), N);
    if (j == N || s == j) return res_.predicted[j];
    const auto& M = sys_.manifold();
    return M.boxplus(res_.predicted[j],
                     (s - j) * M.boxminus(res_.predicted[j + 1], res_.predicted[j]));
  }

  const Qp& lastQp() const { return qp_; }
  const QpSolution& lastSolution() const { return sol_; }
  const Result& lastResult() const { return res_; }

 private:
  using Clock = std::chrono::steady_clock;
  static std::int64_t ns(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
  }

  template <class Mat>
  static void requirePositiveDefinite(const Mat& W, const char* name) {
    if (!W.allFinite()) throw ConfigError(std::string("weight ") + name + " is not finite");
    if ((W - W.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + W.cwiseAbs().maxCoeff())) {
      throw ConfigError(std::string("weight ") + name + " is not symmetric");
    }
    Eigen::LLT<Mat> llt(W);
    if (llt.info() != Eigen::Success) {
      throw ConfigError(std::string("weight ") + name + " is not positive definite");
    }
  }

  void updateStructure() {
    loadReferenceCost();
    qp_.detectStructure();
    qp_.structure.hasAffine = set_.defect != DefectHandling::Off;
    qp_.structure.hasCrossTerm = false;
    qp_.structure.hasStateBounds = false;
    qp_.structure.hasGeneralConstraints = rowsPerStage_ > 0;
    qp_.structure.hasSoftConstraints = anySoft_;
    refStructure_ = qp_.structure;
  }
  // The cost of the reference linearization: δxᵀQδx + δuᵀRδu (the QP layer's is ½ xᵀQx).
  void loadReferenceCost() {
    const int N = set_.horizon;
    for (int k = 0; k <= N; ++k) {
      qp_.Q[k] = 2.0 * Wq_[k];
      qp_.q[k].setZero();
      if (k == N) break;
      qp_.R[k] = 2.0 * Wr_[k];
      qp_.r[k].setZero();
    }
  }
  void loadPlanCost(const Point* xd, const Input* ud);
  bool rolloutPlan(const Point& x, double shift);
  bool rollout(const Point& x, const Input* u, std::vector<Point>& xs) const;
  double merit(const Point* xs, const Input* us, const Point* xd, const Input* ud, double tWindow,
               double mu) const;
  double meritWeight() const;
  void linearizeAlong(const Point* xl, const Input* ul);
  void loadQp(const Point& x, const Point* xd, const Input* ud, const Point* xl, const Input* ul,
              double shift, double tWindow, bool aboutPlan);
  bool takeStep(const Point& x, const Point* xd, const Input* ud, const Input* ul, double tWindow,
                bool fromRollout, double& stepSize, double& phiStart);

  const Result& solveWindow(const Point& x, const Point* xd, const Input* ud, double shift,
                            double t0);
  void loadInputBounds(const Input* ul, double shift);
  void stageInputBox(int k, double shift, Input& lo, Input& hi) const;
  void loadConstraintRows(const Point* xd, const Input* ud, double shift, double t0,
                          bool aboutPlan);

  S sys_;
  Settings set_;
  Qp qp_;
  QpSolution sol_;
  qp::Solver<n, m> solver_;
  std::vector<Point> xdBuf_;
  std::vector<Input> udBuf_;
  Result res_;
  bool havePlan_ = false;
  bool haveT0_ = false;
  double lastT0_ = 0.0;
  std::vector<MatXX> Wq_;  // the MPC's weights Q_k (k < N) and P (k = N)
  std::vector<MatUU> Wr_;
  std::vector<Point> xbar_;  // the plan rolled out (LinearizeAbout::Plan)
  std::vector<Input> ubar_;
  std::vector<Point> xtry_;  // a line-search candidate
  std::vector<Input> utry_;
  double meritBar_ = 0.0;     // φ(x̄, ū), NaN when unknown
  double mu_ = 0.0;           // the merit's L1 weight of hard rows, this step
  bool qpGuessValid_ = true;  // sol_ holds a solved QP (what the next warm start reads)
  qp::QpStructure refStructure_{};
  bool reference_ = true;  // this step is linearized along the reference
  int rowsPerStage_ = 0;
  bool anySoft_ = false;
  bool rateLimited_ = false;
  Input lastU_ = Input::Zero();
  bool haveLastU_ = false;
  Input cmdLo_ = Input::Zero(), cmdHi_ = Input::Zero();  // the box of this step's command
};

template <System S>
bool OnManifoldMpc<S>::rollout(const Point& x, const Input* u, std::vector<Point>& xs) const {
  const int N = set_.horizon;
  try {
    xs[0] = x;
    for (int k = 0; k < N; ++k)
      xs[k + 1] = discreteStep(sys_, xs[k], u[k], set_.dt, set_.discretization);
  } catch (const Error&) {
    return false;  // the rollout overflowed (or left a surface's domain)
  }
  return true;
}

template <System S>
bool OnManifoldMpc<S>::rolloutPlan(const Point& x, double shift) {
  const int N = set_.horizon;
  // the shifted plan, clipped into this step's input box (the rate box moves with the last
  // command): a feasible start, so the QP's step is a descent direction of the merit
  Input lo, hi;
  for (int k = 0; k < N; ++k) {
    stageInputBox(k, shift, lo, hi);
    ubar_[k] = planAt(k + shift).cwiseMax(lo).cwiseMin(hi);
  }
  ubar_[N] = ubar_[N - 1];
  if (!rollout(x, ubar_.data(), xbar_)) return false;  // linearize along the reference
  meritBar_ = std::numeric_limits<double>::quiet_NaN();
  return true;
}

template <System S>
double OnManifoldMpc<S>::merit(const Point* xs, const Input* us, const Point* xd, const Input* ud,
                               double tWindow, double mu) const {
  const int N = set_.horizon;
  const auto& M = sys_.manifold();
  double phi = 0.0;
  for (int k = 0; k <= N; ++k) {
    const VecX e = M.boxminus(xs[k], xd[k]);
    phi += e.dot(Wq_[k] * e);
    if (k == N) break;
    const Input du = us[k] - ud[k];
    phi += du.dot(Wr_[k] * du);
  }
  if (rowsPerStage_ == 0) return phi;
  typename StageConstraint<S>::RowX Hx;
  typename StageConstraint<S>::RowU Hu;
  for (int k = 0; k <= N; ++k) {
    const int ku = std::min(k, N - 1);
    const typename StageConstraint<S>::Stage stage{k, tWindow + k * set_.dt, &xd[k], &ud[ku]};
    for (const auto& c : set_.constraints) {
      if ((c->usesInput() && k == N) || (!c->usesInput() && k == 0)) continue;
      for (int j = 0; j < c->rows(); ++j) {
        const double v = std::max(0.0, c->evaluate(j, sys_, xs[k], us[ku], stage, Hx, Hu));
        phi += c->soft() ? c->l1 * v + 0.5 * c->l2 * v * v : mu * v;
      }
    }
  }
  return phi;
}

template <System S>
double OnManifoldMpc<S>::meritWeight() const {
  double lam = 0.0;  // the largest multiplier of a hard row
  for (int k = 0; k <= set_.horizon; ++k)
    for (int i = 0; i < qp_.ng[k]; ++i)
      if (qp_.zg[k][i] == 0.0 && qp_.Zg[k][i] == 0.0)
        lam = std::max(lam, std::abs(sol_.lam_g[k][i]));
  return std::max(set_.sqp.meritPenalty, 2.0 * lam);
}

template <System S>
bool OnManifoldMpc<S>::takeStep(const Point& x, const Point* xd, const Input* ud, const Input* ul,
                                double tWindow, bool fromRollout, double& stepSize,
                                double& phiStart) {
  const int N = set_.horizon;
  mu_ = std::max(mu_, meritWeight());  // non-decreasing within a step
  const double mu = mu_;
  const bool search = set_.sqp.lineSearch && fromRollout;
  double phi0 = 0.0, slope = 0.0;
  if (search) {
    // φ at α = 0 and the decrease the QP's model predicts for the full step: the linear cost
    // terms on (ε, η) (the rollout's first-order change is the QP's ε: no defect about a
    // rollout) and the change of the rows' penalties, the rows being exact linearizations about
    // the rollout (value −d at 0, C ε + D η − d at the step). Negative for a solved QP.
    phi0 = merit(xbar_.data(), ubar_.data(), xd, ud, tWindow, mu);
    for (int k = 0; k <= N; ++k) {
      slope += qp_.q[k].dot(sol_.x[k]);
      if (k < N) slope += qp_.r[k].dot(sol_.u[k]);
      for (int i = 0; i < qp_.ng[k]; ++i) {
        const double h0 = std::max(0.0, -qp_.d[k][i]);
        double h1 = qp_.C[k].row(i).dot(sol_.x[k]) - qp_.d[k][i];
        if (k < N) h1 += qp_.D[k].row(i).dot(sol_.u[k]);
        h1 = std::max(0.0, h1);
        const double z = qp_.zg[k][i], Z = qp_.Zg[k][i];
        slope +=
            z > 0.0 || Z > 0.0 ? z * (h1 - h0) + 0.5 * Z * (h1 * h1 - h0 * h0) : mu * (h1 - h0);
      }
    }
    slope = std::min(slope, 0.0);  // no predicted decrease (round-off): ask for any decrease
  }
  phiStart = search ? phi0 : std::numeric_limits<double>::quiet_NaN();
  // Backtracking: α = 1, ½, …, 2^-kMaxHalvings until φ(α) ≤ φ(0) + 10⁻⁴ α·slope. None: the
  // iterate stays (α = 0, the merit does not grow) and the iterations stop.
  constexpr int kMaxHalvings = 5;
  double alpha = 1.0, phi = std::numeric_limits<double>::quiet_NaN();
  bool accepted = false;
  for (int ls = 0; ls <= kMaxHalvings; ++ls, alpha *= 0.5) {
    for (int k = 0; k < N; ++k) utry_[k] = ul[k] + alpha * sol_.u[k];
    utry_[N] = utry_[N - 1];
    if (!rollout(x, utry_.data(), xtry_)) continue;  // overflow: a shorter step
    phi = merit(xtry_.data(), utry_.data(), xd, ud, tWindow, mu);
    if (!search || phi <= phi0 + 1e-4 * alpha * slope) {
      accepted = true;
      break;
    }
  }
  if (!accepted) {
    if (!search) return false;  // not even a short step from the reference is representable
    meritBar_ = phi0;
    stepSize = 0.0;  // stop: the iterate (x̄, ū) stays the plan
    return true;
  }
  std::swap(xbar_, xtry_);  // swaps the buffers, no allocation
  std::swap(ubar_, utry_);
  meritBar_ = phi;
  double big = 0.0;
  for (int k = 0; k <= N; ++k) {
    big = std::max(big, sol_.x[k].cwiseAbs().maxCoeff());
    if (k < N) big = std::max(big, sol_.u[k].cwiseAbs().maxCoeff());
  }
  stepSize = alpha * big;
  return true;
}

template <System S>
void OnManifoldMpc<S>::loadPlanCost(const Point* xd, const Input* ud) {
  const int N = set_.horizon;
  const auto& M = sys_.manifold();
  MatXX T;
  for (int k = 0; k <= N; ++k) {
    const VecX e = M.boxminus(xbar_[k], xd[k]);
    boxminusJacobian(M, xd[k], e, T);
    const MatXX WT = Wq_[k] * T;
    qp_.Q[k].noalias() = 2.0 * T.transpose() * WT;
    qp_.q[k].noalias() = 2.0 * WT.transpose() * e;
    if (k == N) break;
    qp_.R[k] = 2.0 * Wr_[k];
    qp_.r[k].noalias() = 2.0 * Wr_[k] * (ubar_[k] - ud[k]);
  }
}

template <System S>
void OnManifoldMpc<S>::stageInputBox(int k, double shift, Input& lo, Input& hi) const {
  lo = set_.uMin;
  hi = set_.uMax;
  if (!(rateLimited_ && haveLastU_)) return;
  // the rate box about the previous command, widening by uRateMax·Δt per stage
  const double T = std::isfinite(shift) ? std::max(shift, 0.0) * set_.dt : set_.dt;
  const double span = T + k * set_.dt;  // may be 0 (the same time twice): no change allowed
  for (int i = 0; i < m; ++i) {
    if (!std::isfinite(set_.uRateMax[i])) continue;  // no limit (and no ∞·0)
    const double w = set_.uRateMax[i] * span;
    lo[i] = std::max(lo[i], lastU_[i] - w);
    hi[i] = std::min(hi[i], lastU_[i] + w);
  }
}

template <System S>
void OnManifoldMpc<S>::loadInputBounds(const Input* ud, double shift) {
  const int N = set_.horizon;
  for (int k = 0; k < N; ++k) {
    Input lo, hi;
    stageInputBox(k, shift, lo, hi);
    if (k == 0) {  // the command's own box, unrounded (lbu_0 + u_0 need not give it back)
      cmdLo_ = lo;
      cmdHi_ = hi;
    }
    qp_.lbu[k] = lo - ud[k];
    qp_.ubu[k] = hi - ud[k];
  }
}

template <System S>
void OnManifoldMpc<S>::loadConstraintRows(const Point* xd, const Input* ud, double shift, double t0,
                                          bool aboutPlan) {
  const int N = set_.horizon;
  const auto& M = sys_.manifold();
  typename StageConstraint<S>::RowX Hx, C;
  typename StageConstraint<S>::RowU Hu;
  MatXX J;
  for (int k = 0; k <= N; ++k) {
    // The linearization point: about the plan, x̄_k itself (rows in the plan's chart, exact at
    // x̄_k); about the reference, the previous plan shifted by the elapsed time, else x^d_k.
    const Point& xref = aboutPlan ? xbar_[k] : xd[k];
    const Input& uref = aboutPlan ? ubar_[k] : ud[std::min(k, N - 1)];
    Point x1 = xref;
    Input ubar = uref;
    VecX dbar = VecX::Zero();
    J.setIdentity();
    if (!aboutPlan && havePlan_) {
      try {
        dbar = M.boxminus(predictedAt(k + shift), xref);
        x1 = M.boxplus(xref, dbar, &J);
        if (k < N) ubar = planAt(k + shift);
      } catch (const Error&) {  // a plan the chart cannot reach: linearize at the reference
        x1 = xref;
        ubar = uref;
        dbar.setZero();
        J.setIdentity();
      }
    }
    const typename StageConstraint<S>::Stage stage{k, t0 + k * set_.dt, &xd[k],
                                                   &ud[std::min(k, N - 1)]};
    // Fixed row slots (what the multipliers' warm start shifts from stage k + 1 to k): the rows
    // of the input constraints first, then those of the state constraints. Stage 0 has no state
    // rows (x_0 is measured); stage N has no input, its input slots hold the inactive row 0 ≤ 1.
    int row = 0;
    for (const bool inputPass : {true, false}) {
      for (const auto& c : set_.constraints) {
        if (c->usesInput() != inputPass) continue;
        const int rows = c->rows();
        if (!inputPass && k == 0) continue;
        for (int j = 0; j < rows; ++j, ++row) {
          if (inputPass && k == N) {
            qp_.C[k].row(row).setZero();
            qp_.D[k].row(row).setZero();
            qp_.d[k][row] = 1.0;
            qp_.zg[k][row] = qp_.Zg[k][row] = 0.0;
            continue;
          }
          const double h = c->evaluate(j, sys_, x1, ubar, stage, Hx, Hu);
          C.noalias() = Hx * J;
          qp_.C[k].row(row) = C;
          qp_.D[k].row(row) = Hu;
          qp_.d[k][row] = -h + C.dot(dbar) + (k < N ? Hu.dot(ubar - uref) : 0.0);
          qp_.zg[k][row] = c->l1;
          qp_.Zg[k][row] = c->l2;
        }
      }
    }
    qp_.ng[k] = row;
  }
}

template <System S>
void OnManifoldMpc<S>::linearizeAlong(const Point* xl, const Input* ul) {
  for (int k = 0; k < set_.horizon; ++k) {
    linearizeStage(sys_, xl[k], ul[k], xl[k + 1], set_.dt, set_.defect, qp_.A[k], qp_.B[k],
                   qp_.c[k], set_.jacobians, set_.discretization);
  }
}

template <System S>
void OnManifoldMpc<S>::loadQp(const Point& x, const Point* xd, const Input* ud, const Point* xl,
                              const Input* ul, double shift, double tWindow, bool aboutPlan) {
  if (aboutPlan) {
    loadPlanCost(xd, ud);
    qp_.structure = refStructure_;
    qp_.structure.diagonalQ = false;
  } else if (!reference_) {
    loadReferenceCost();
    qp_.structure = refStructure_;
  }
  reference_ = !aboutPlan;
  qp_.x0 = sys_.manifold().boxminus(x, xl[0]);
  loadInputBounds(ul, shift);
  if (rowsPerStage_ > 0) loadConstraintRows(xd, ud, shift, tWindow, aboutPlan);
}

template <System S>
const typename OnManifoldMpc<S>::Result& OnManifoldMpc<S>::solveWindow(
    const Point& x, const Point* xd, const Input* ud, double shift, double tWindow) {
  const auto t0 = Clock::now();
  const auto& M = sys_.manifold();
  const int N = set_.horizon;
  M.validate(x);
  for (int k = 0; k <= N; ++k) M.validate(xd[k]);
  for (int k = 0; k < N; ++k) detail::requireFinite(ud[k], "OnManifoldMpc::step: reference input");

  const bool iterate = set_.linearizeAbout == LinearizeAbout::Plan;
  bool aboutPlan = iterate && havePlan_ && rolloutPlan(x, shift);
  // the linearization trajectory (x^l_k, u^l_k): the reference, or the plan rolled out
  const Point* xl = aboutPlan ? xbar_.data() : xd;
  const Input* ul = aboutPlan ? ubar_.data() : ud;
  linearizeAlong(xl, ul);
  const auto t1 = Clock::now();
  loadQp(x, xd, ud, xl, ul, shift, tWindow, aboutPlan);
  const auto t2 = Clock::now();

  if (set_.warmStart && havePlan_ && qpGuessValid_) {
    // About the plan the previous correction (ε, η) is already inside x̄, ū: the primal guess
    // is 0 (the interior point reads it; the active sets read only multipliers).
    // In Plan mode the previous solution is relative to the previous plan, not to this
    // step's reference either: no primal guess in both cases.
    if (iterate) {
      for (auto& v : sol_.x) v.setZero();
      for (auto& v : sol_.u) v.setZero();
    }
    solver_.warmStart(sol_, shift);
  } else {
    solver_.coldStart();
  }
  const qp::Status st = solver_.solve(qp_, sol_);
  const char* message = sol_.info.message;
  qpGuessValid_ = true;
  const auto t3 = Clock::now();
  std::int64_t linNs = ns(t0, t1), buildNs = ns(t1, t2), solveNs = ns(t2, t3);
  res_.iterations = sol_.info.iterations;
  res_.sqpIterations = 1;
  res_.meritCount = 0;
  mu_ = 0.0;

  // SQP: step along the QP's solution on the rollout, then iterate about the new rollout.
  bool stepped = false;  // the plan is the rollout (x̄, ū)
  if (iterate && st == qp::Status::Solved) {
    std::int64_t lastNs = ns(t0, t3);
    for (;;) {
      const auto ta = Clock::now();
      double stepSize = 0.0, phiStart = 0.0;
      const bool took = takeStep(x, xd, ud, ul, tWindow, aboutPlan, stepSize, phiStart);
      if (res_.meritCount == 0 && aboutPlan) res_.merit[res_.meritCount++] = phiStart;
      if (!took) break;
      const auto ts = Clock::now();
      stepped = true;
      aboutPlan = true;
      xl = xbar_.data();
      ul = ubar_.data();
      if (res_.meritCount < static_cast<int>(res_.merit.size()))
        res_.merit[res_.meritCount++] = meritBar_;
      const double elapsed = 1e-9 * static_cast<double>(ns(t0, Clock::now()) + lastNs);
      if (stepSize <= set_.sqp.tolerance || res_.sqpIterations >= set_.sqp.maxIterations ||
          elapsed > set_.sqp.timeBudget)
        break;
      linearizeAlong(xl, ul);
      const auto tb = Clock::now();
      loadQp(x, xd, ud, xl, ul, shift, tWindow, true);
      const auto tc = Clock::now();
      for (auto& v : sol_.x) v.setZero();
      for (auto& v : sol_.u) v.setZero();
      if (set_.warmStart)
        solver_.warmStart(sol_, 0.0);
      else
        solver_.coldStart();
      const qp::Status sti = solver_.solve(qp_, sol_);
      const auto td = Clock::now();
      linNs += ns(ts, tb);  // the step's rollouts count in the total only
      buildNs += ns(tb, tc);
      solveNs += ns(tc, td);
      lastNs = ns(ta, td);
      res_.iterations += sol_.info.iterations;
      ++res_.sqpIterations;
      // a later QP that fails leaves the last iterate, a rollout of the model, as the plan
      if (sti != qp::Status::Solved) {
        qpGuessValid_ = false;  // what the failed solve left is no warm start
        message = "solved; a later SQP iteration's QP was not (its last iterate is the plan)";
        break;
      }
    }
  }

  res_.status = st;
  res_.message = message;
  bool ok = st == qp::Status::Solved;
  if (ok) {
    // The solver's final check made sol_ a finite KKT point; the plan and the predictions must be
    // representable too (u^d + δu can overflow, and x^d ⊞ δx throws for a δx too large for ⊞).
    // After an SQP step the plan is the rollout (x̄, ū), finite by construction of the rollout.
    for (int k = 0; k < N; ++k) res_.plan[k] = stepped ? ubar_[k] : Input(ul[k] + sol_.u[k]);
    for (int k = 0; k < N && ok; ++k) ok = res_.plan[k].allFinite();
    try {
      for (int k = 0; k <= N && ok; ++k)
        res_.predicted[k] = stepped ? xbar_[k] : M.boxplus(xl[k], sol_.x[k]);
    } catch (const Error&) {
      ok = false;
    }
    if (!ok) {
      res_.status = qp::Status::NumericalFailure;
      res_.message = "the plan or the predicted states are not representable (too far away)";
    }
  }
  // the command's box: [u_min, u_max] and the rate box about the previous command
  const Input& lo = cmdLo_;
  const Input& hi = cmdHi_;
  if (ok) {
    res_.fallback = false;
    res_.u = res_.plan[0].cwiseMax(lo).cwiseMin(hi);
    havePlan_ = true;
  } else {
    res_.fallback = true;
    const Input safe = havePlan_ ? planAt(shift) : ud[0];
    res_.u = safe.cwiseMax(lo).cwiseMin(hi);
    for (int k = 0; k <= N; ++k) res_.predicted[k] = xd[k];
    for (int k = 0; k < N; ++k) res_.plan[k] = ud[k];
    havePlan_ = false;
  }
  // Bounds are validated (u_min < +inf, u_max > -inf) and the previous command lies within
  // them, so lo ≤ hi, lo < +inf, hi > -inf: 0 clipped to [lo, hi] is finite.
  if (!res_.u.allFinite()) [[unlikely]]
    res_.u = Input::Zero().cwiseMax(lo).cwiseMin(hi);
  lastU_ = res_.u;
  haveLastU_ = true;
  const auto t4 = Clock::now();
  res_.timing = Timing{linNs, buildNs, solveNs, ns(t0, t4)};
  return res_;
}

template <System S>
OnManifoldMpc<S>::OnManifoldMpc(S system, const Settings& settings)
    : sys_(std::move(system)), set_(settings) {
  set_.validate();
  const int N = set_.horizon;
  for (const auto& c : set_.constraints) {
    rowsPerStage_ += c->rows();
    anySoft_ = anySoft_ || c->soft();
  }
  rateLimited_ = (set_.uRateMax.array() < qp::kInf).any();
  qp_.setup(N, rowsPerStage_);
  sol_.setup(N, rowsPerStage_);
  qp::SolverSettings solverSettings = set_.solver;
  solverSettings.measureTime = false;  // step() times the solve itself
  solver_.setSettings(solverSettings);
  solver_.setup(N, rowsPerStage_);
  xdBuf_.assign(N + 1, sys_.manifold().identity());
  udBuf_.assign(N + 1, Input::Zero());
  res_.predicted.assign(N + 1, sys_.manifold().identity());
  res_.plan.assign(N, Input::Zero());
  // The weights were validated with the settings; one structure pass (O(N), where N calls of
  // setStageWeights would each rescan all stages).
  Wq_.assign(N + 1, set_.Q);
  Wq_[N] = set_.P;
  Wr_.assign(N, set_.R);
  xbar_.assign(N + 1, sys_.manifold().identity());
  ubar_.assign(N + 1, Input::Zero());
  xtry_.assign(N + 1, sys_.manifold().identity());
  utry_.assign(N + 1, Input::Zero());
  res_.merit.assign(set_.sqp.maxIterations + 1, std::numeric_limits<double>::quiet_NaN());
  updateStructure();
}

template <System S>
void OnManifoldMpc<S>::Settings::validate() const {
  if (maxHorizon < 1)
    throw ConfigError("MPC settings: maxHorizon must be >= 1, got " + std::to_string(maxHorizon));
  if (horizon < 1)
    throw ConfigError("MPC settings: horizon N must be >= 1, got " + std::to_string(horizon));
  if (horizon > maxHorizon) {
    throw ConfigError("MPC settings: horizon N = " + std::to_string(horizon) +
                      " exceeds maxHorizon = " + std::to_string(maxHorizon) +
                      " (memory and construction grow linearly in N; raise Settings::maxHorizon "
                      "to allow a longer horizon)");
  }
  if (!(std::isfinite(dt) && dt > 0.0))
    throw ConfigError("MPC settings: dt must be positive and finite");
  if (!supportsJacobianMethod<S>(jacobians))
    throw ConfigError(std::string("MPC settings: jacobians = ") + toString(jacobians) +
                      ", but the system has no " +
                      (jacobians == JacobianMethod::AutoDiff
                           ? "flowLocal (the autodiff hook)"
                           : "flowJacobians or flowAndJacobians (the analytic hooks)"));
  requirePositiveDefinite(Q, "Q");
  requirePositiveDefinite(R, "R");
  requirePositiveDefinite(P, "P");
  for (int i = 0; i < m; ++i) {
    const std::string which = " for input " + std::to_string(i);
    if (std::isnan(uMin[i]) || std::isnan(uMax[i]))
      throw ConfigError("MPC settings: NaN input bound (u_min or u_max)" + which);
    if (uMin[i] == qp::kInf)
      throw ConfigError("MPC settings: u_min = +inf" + which +
                        " (a lower bound is finite, or -inf for none)");
    if (uMax[i] == -qp::kInf)
      throw ConfigError("MPC settings: u_max = -inf" + which +
                        " (an upper bound is finite, or +inf for none)");
    if (!(uMin[i] <= uMax[i])) throw ConfigError("MPC settings: u_min > u_max" + which);
  }
  for (int i = 0; i < m; ++i) {
    if (!(uRateMax[i] > 0.0))
      throw ConfigError("MPC settings: uRateMax for input " + std::to_string(i) +
                        " must be positive (+inf for none), got " + std::to_string(uRateMax[i]));
  }
  long rows = 0;
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    const auto& c = constraints[i];
    const std::string which = "MPC settings: constraint " + std::to_string(i);
    if (!c) throw ConfigError(which + " is null");
    if (c->rows() < 0) throw ConfigError(which + " (" + c->name() + ") has a negative row count");
    if (!(std::isfinite(c->l1) && c->l1 >= 0.0 && std::isfinite(c->l2) && c->l2 >= 0.0))
      throw ConfigError(which + " (" + c->name() +
                        "): soft weights l1, l2 must be finite and >= 0");
    rows += c->rows();
  }
  if (rows > 10000)
    throw ConfigError("MPC settings: the constraints give " + std::to_string(rows) +
                      " rows per stage (at most 10000)");
  if (solver.maxIterations < 1)
    throw ConfigError("MPC settings: solver.maxIterations must be >= 1");
  if (sqp.maxIterations < 1 || sqp.maxIterations > 1000)
    throw ConfigError("MPC settings: sqp.maxIterations must be in [1, 1000], got " +
                      std::to_string(sqp.maxIterations));
  if (!(sqp.timeBudget > 0.0))
    throw ConfigError("MPC settings: sqp.timeBudget must be positive (+inf for none)");
  if (!(std::isfinite(sqp.tolerance) && sqp.tolerance >= 0.0))
    throw ConfigError("MPC settings: sqp.tolerance must be finite and >= 0");
  if (!(std::isfinite(sqp.meritPenalty) && sqp.meritPenalty > 0.0))
    throw ConfigError("MPC settings: sqp.meritPenalty must be positive and finite");
  if (const char* msg = solver.error()) throw ConfigError(std::string("MPC settings: ") + msg);
}

}  // namespace ommpc
