#pragma once
/// \file
/// One interface over the OCP-QP solvers: `Solver<NX, NU>` dispatches on settings.kind.
///
///   ommpc::qp::OcpQp<9, 4> qp(N);          // fill A, B, Q, R, bounds, x0, structure flags
///   ommpc::qp::Solver<9, 4> solver(N);      // setup: all allocation happens here
///   ommpc::qp::Solution<9, 4> sol(N);
///   solver.solve(qp, sol);                  // allocation free
///   solver.warmStart(sol);                  // next solve starts from sol shifted by 1 stage
#include <string>

#include "ommpc/errors.hpp"
#include "ommpc/qp/active_set_solver.hpp"
#include "ommpc/qp/alm_solver.hpp"
#include "ommpc/qp/ipm_solver.hpp"
#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::qp {

template <int NX, int NU>
class Solver {
 public:
  using Qp = OcpQp<NX, NU>;
  using Sol = Solution<NX, NU>;

  Solver() = default;
  /// Throws ConfigError for N < 0, ngMax < 0 or invalid settings (SolverSettings::validate).
  explicit Solver(int N, int ngMax = 0, const SolverSettings& s = {}) : settings_(s) {
    settings_.validate();
    setup(N, ngMax);
  }

  /// Throws ConfigError for N < 0 or ngMax < 0.
  void setup(int N, int ngMax = 0) {
    if (N < 0 || ngMax < 0) {
      throw ConfigError("qp::Solver::setup: N and ngMax must be >= 0, got N = " +
                        std::to_string(N) + ", ngMax = " + std::to_string(ngMax));
    }
    N_ = N;
    ngMax_ = ngMax;
    ipm_.setup(N, ngMax);
    as_.setup(N, ngMax);
    alm_.setup(N, ngMax);
    polished_.setup(N, ngMax);
    applySettings();
  }
  /// Throws ConfigError naming the field for invalid settings (the old ones are kept then).
  void setSettings(const SolverSettings& s) {
    s.validate();
    settings_ = s;
    applySettings();
  }
  const SolverSettings& settings() const { return settings_; }
  int N() const { return N_; }

  /// Solves `qp` into `sol` (set `sol` up with the same N beforehand to avoid allocation).
  /// ActiveSet on a QP with state bounds or general rows runs the augmented-Lagrangian outer
  /// loop over the active set (alm_solver.hpp). InteriorPoint on such a QP polishes its answer
  /// with the active set (see polish()). Auto on such a QP: a cold solve (no warmStart() since
  /// the last solve) with N >= kAutoInteriorPointN and no soft constraints runs the polished
  /// interior point, any other the augmented Lagrangian, and each falls back to the other where
  /// it fails (not where it proved the QP infeasible). Measured on the constrained family of
  /// shared/bench/qp-family.md: cold, the active set's tail grows with the number of active
  /// state constraints (p99 198 us at N = 12, 2.5 ms at N = 20) while the interior point's stays
  /// near 1.5x its median (192 and 366 us); warm, the active set is ~7x faster in median.
  /// Throws ConfigError when the QP's horizon or stage-array sizes differ from the setup (checked
  /// whatever validateInput says). Solved means the final check passed (detail/verify.hpp): the
  /// solution is finite and a KKT point to the tolerance; no status leaves a NaN in `sol`.
  Status solve(const Qp& qp, Sol& sol) {
    detail::requireStructure(qp, N_, "qp::Solver::solve");
    const bool warm = warm_;
    warm_ = false;
    const bool nonInput = detail::hasNonInputConstraints(qp);
    lastNonInput_ = nonInput;
    if (settings_.kind == SolverKind::InteriorPoint) {
      last_ = SolverKind::InteriorPoint;
      return interiorPoint(qp, sol);
    }
    if (!nonInput) {
      last_ = SolverKind::ActiveSet;
      return as_.solve(qp, sol);
    }
    const bool ipmFirst = settings_.kind == SolverKind::Auto && !warm &&
                          N_ >= kAutoInteriorPointN && !detail::hasSoftConstraints(qp);
    if (ipmFirst) {
      last_ = SolverKind::InteriorPoint;
      ipm_.coldStart();
      const Status st = interiorPoint(qp, sol);
      if (st == Status::Solved || st == Status::Infeasible || st == Status::InvalidInput) return st;
      alm_.coldStart();  // the active set where the interior point failed
    }
    last_ = SolverKind::ActiveSet;
    const Status st = alm_.solve(qp, sol);
    if (settings_.kind != SolverKind::Auto || ipmFirst || st == Status::Solved ||
        st == Status::Infeasible || st == Status::InvalidInput || detail::hasSoftConstraints(qp))
      return st;
    last_ = SolverKind::InteriorPoint;  // Auto: the interior point where the active set failed
    ipm_.coldStart();
    return interiorPoint(qp, sol);
  }
  /// Auto runs the interior point first on cold constrained solves from this horizon on.
  static constexpr int kAutoInteriorPointN = 12;
  /// Next solve() starts from `prev` shifted by `shift` stages (receding horizon). Only the
  /// solver that will run is warm-started: the interior point when the settings name it, else
  /// the one that ran last (both before the first solve) — in a receding-horizon loop the next
  /// QP has the same constraint structure, so it runs the same solver.
  void warmStart(const Sol& prev, double shift = 1.0) {
    warm_ = true;
    const bool ipmOnly = settings_.kind == SolverKind::InteriorPoint;
    if (ipmOnly || last_ != SolverKind::ActiveSet) ipm_.warmStart(prev, shift);
    if (!ipmOnly && (last_ != SolverKind::InteriorPoint || lastNonInput_)) {
      if (lastNonInput_)
        alm_.warmStart(prev, shift);
      else
        as_.warmStart(prev, shift);
    }
  }
  void coldStart() {
    warm_ = false;
    ipm_.coldStart();
    as_.coldStart();
    alm_.coldStart();
  }

  InteriorPointSolver<NX, NU>& interiorPoint() { return ipm_; }
  ActiveSetSolver<NX, NU>& activeSet() { return as_; }
  AugmentedLagrangianSolver<NX, NU>& augmentedLagrangian() { return alm_; }

 private:
  // The interior point, polished on a QP with state bounds or rows.
  // The polish re-validates nothing (the interior point validated the same QP) and the
  // interior point's final check runs only where its answer is kept.
  Status interiorPoint(const Qp& qp, Sol& sol) {
    if (!detail::hasNonInputConstraints(qp)) return ipm_.solve(qp, sol);
    ipm_.finalCheck = false;
    const Status st = ipm_.solve(qp, sol);
    ipm_.finalCheck = true;
    if (st == Status::Solved || st == Status::NumericalFailure || st == Status::MaxIterations)
      return polish(qp, sol, st);
    return st;
  }
  // An interior-point answer with state bounds or rows meets the KKT tolerance, but on the
  // ill-conditioned MPC QPs that can leave u_0 1e-5 from the optimum (measured on the
  // constrained family). The augmented-Lagrangian active set, started from its multipliers, makes
  // it exact in one or two inner solves; where that fails the interior point's answer stands.
  // Near the optimum the barrier Hessian can lose definiteness in floating point (12 of 2000
  // cold QPs at N = 40): the last iterate is as good a start, so a NumericalFailure or
  // MaxIterations is polished too, and is Solved only if the active set solves it.
  Status polish(const Qp& qp, Sol& sol, Status ipmStatus) {
    const int ipmIterations = sol.info.iterations;
    polished_ = sol;  // same sizes: no allocation
    alm_.warmStart(polished_, 0.0);
    alm_.settings.validateInput = false;
    const Status ps = alm_.solve(qp, sol);
    alm_.settings.validateInput = settings_.validateInput;
    if (ps == Status::Solved) {
      sol.info.solver = SolverKind::InteriorPoint;
      sol.info.iterations += ipmIterations;
      sol.info.message = ipmStatus == Status::Solved
                             ? "solved (interior point, made exact by the active set)"
                             : "solved (active set from the interior point's last iterate)";
      return Status::Solved;
    }
    sol = polished_;
    if (ipmStatus == Status::Solved) {
      if (const char* msg = ipm_.check(qp, sol)) {
        detail::clearNonFinite(qp, sol);
        sol.info.message = msg;
        sol.info.status = Status::NumericalFailure;
        return Status::NumericalFailure;
      }
    }
    return ipmStatus;
  }

  void applySettings() {
    ipm_.settings = settings_;
    as_.settings = settings_;
    alm_.settings = settings_;
  }
  SolverSettings settings_;
  SolverKind last_ = SolverKind::Auto;  ///< the solver of the last solve() (Auto: none yet)
  bool lastNonInput_ = false;  ///< the last QP had state bounds or rows (alm_ warm-starts next)
  bool warm_ = false;          ///< warmStart() was called since the last solve()
  int N_ = 0, ngMax_ = 0;
  InteriorPointSolver<NX, NU> ipm_;
  ActiveSetSolver<NX, NU> as_;
  AugmentedLagrangianSolver<NX, NU> alm_;
  Sol polished_;  ///< the interior point's answer while the active set polishes it
};

}  // namespace ommpc::qp
