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
  /// ActiveSet (or Auto) on a QP with state bounds or general rows runs the augmented-Lagrangian
  /// outer loop over the active set (alm_solver.hpp); Auto falls back to the interior point if
  /// that fails (not if it proves the QP infeasible). InteriorPoint on such a QP polishes its
  /// answer with the active set (see polish()).
  /// Throws ConfigError when the QP's horizon or stage-array sizes differ from the setup (checked
  /// whatever validateInput says). Solved means the final check passed (detail/verify.hpp): the
  /// solution is finite and a KKT point to the tolerance; no status leaves a NaN in `sol`.
  Status solve(const Qp& qp, Sol& sol) {
    detail::requireStructure(qp, N_, "qp::Solver::solve");
    if (settings_.kind == SolverKind::InteriorPoint) {
      last_ = SolverKind::InteriorPoint;
      const Status st = ipm_.solve(qp, sol);
      return st == Status::Solved && detail::hasNonInputConstraints(qp) ? polish(qp, sol) : st;
    }
    last_ = SolverKind::ActiveSet;
    if (!detail::hasNonInputConstraints(qp)) {
      lastAlm_ = false;
      return as_.solve(qp, sol);
    }
    lastAlm_ = true;
    const Status st = alm_.solve(qp, sol);
    if (settings_.kind != SolverKind::Auto || st == Status::Solved || st == Status::Infeasible ||
        st == Status::InvalidInput || detail::hasSoftConstraints(qp))
      return st;
    last_ = SolverKind::InteriorPoint;  // Auto: the interior point where the active set failed
    ipm_.coldStart();
    return ipm_.solve(qp, sol);
  }
  /// Next solve() starts from `prev` shifted by `shift` stages (receding horizon). Only the
  /// solver that will run is warm-started: the interior point when the settings name it, else
  /// the one that ran last (both before the first solve) — in a receding-horizon loop the next
  /// QP has the same constraint structure, so it runs the same solver.
  void warmStart(const Sol& prev, double shift = 1.0) {
    const bool ipmOnly = settings_.kind == SolverKind::InteriorPoint;
    if (ipmOnly || last_ != SolverKind::ActiveSet) ipm_.warmStart(prev, shift);
    if (!ipmOnly && last_ != SolverKind::InteriorPoint) {
      if (lastAlm_)
        alm_.warmStart(prev, shift);
      else
        as_.warmStart(prev, shift);
    }
  }
  void coldStart() {
    ipm_.coldStart();
    as_.coldStart();
    alm_.coldStart();
  }

  InteriorPointSolver<NX, NU>& interiorPoint() { return ipm_; }
  ActiveSetSolver<NX, NU>& activeSet() { return as_; }
  AugmentedLagrangianSolver<NX, NU>& augmentedLagrangian() { return alm_; }

 private:
  // An interior-point answer with state bounds or rows meets the KKT tolerance, but on the
  // ill-conditioned MPC QPs that can leave u_0 1e-5 from the optimum (measured on the
  // constrained family). The augmented-Lagrangian active set, started from its multipliers, makes
  // it exact in one or two inner solves; where that fails the interior point's answer stands.
  Status polish(const Qp& qp, Sol& sol) {
    const int ipmIterations = sol.info.iterations;
    polished_ = sol;  // same sizes: no allocation
    alm_.warmStart(polished_, 0.0);
    if (alm_.solve(qp, sol) == Status::Solved) {
      sol.info.solver = SolverKind::InteriorPoint;
      sol.info.iterations += ipmIterations;
      sol.info.message = "solved (interior point, made exact by the active set)";
      return Status::Solved;
    }
    sol = polished_;
    return Status::Solved;
  }

  void applySettings() {
    ipm_.settings = settings_;
    as_.settings = settings_;
    alm_.settings = settings_;
  }
  SolverSettings settings_;
  SolverKind last_ = SolverKind::Auto;  ///< the solver of the last solve() (Auto: none yet)
  bool lastAlm_ = false;  ///< the last active-set solve had state bounds or rows (alm_)
  int N_ = 0, ngMax_ = 0;
  InteriorPointSolver<NX, NU> ipm_;
  ActiveSetSolver<NX, NU> as_;
  AugmentedLagrangianSolver<NX, NU> alm_;
  Sol polished_;  ///< the interior point's answer while the active set polishes it
};

}  // namespace ommpc::qp
