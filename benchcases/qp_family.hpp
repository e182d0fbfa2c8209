#pragma once
/// \file
/// The standard quadrotor error-state OCP-QP benchmark family (see docs/qp.md):
/// NX = 9 (dp, dv, dtheta), NU = 4 (da_T, domega), dt = 0.01, input boxes only; and its
/// constrained variant (velocity-error boxes |dv_k,i| <= 3 and the four attitude-error rows
/// |dtheta_x +- dtheta_y| <= 0.6 at stages 1..N, initial attitude error drawn in [-0.2, 0.2]).
#include <cstdint>
#include <random>
#include <vector>

#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::bench {

using FamilyQp = qp::OcpQp<9, 4>;

/// Reference trajectory state of one family member (stage 0 of its horizon).
struct QpReference {
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  double aT0 = 10.0;
  Eigen::Vector3d w0 = Eigen::Vector3d::Zero();
  double da = 0.0;
  Eigen::Vector3d dw = Eigen::Vector3d::Zero();
  int k0 = 0;  ///< stage offset along the ramps (advances by one per warm step)
};

class QpFamily {
 public:
  static constexpr double kDt = 0.01;

  static constexpr int kRows = 4;  ///< general rows per stage of the constrained family

  QpFamily(int N, std::uint64_t seed, bool constrained = false);
  int N() const { return N_; }
  bool constrained() const { return constrained_; }

  /// Allocates `qp` for this family (N stages, structure flags, constant Q/R/P).
  void setupQp(FamilyQp& qp) const;
  /// Draws an independent QP (random reference and initial error) into `qp`
  /// (qp must come from setupQp; no allocation).  `ref` receives its reference.
  void drawCold(FamilyQp& qp, QpReference& ref);
  /// Advances the reference by one step (stages shift by one, one stage appended) and sets
  /// x0 = x1 (previous solution's predicted next error) + small uniform noise
  /// (+-0.005 m, +-0.01 m/s, +-0.005 rad).
  void advanceWarm(FamilyQp& qp, QpReference& ref, const Eigen::Matrix<double, 9, 1>& x1);
  /// Writes the stage matrices and bounds of `ref` into `qp` (x0 untouched).
  void fillStages(FamilyQp& qp, const QpReference& ref) const;

 private:
  int N_;
  bool constrained_;
  std::mt19937_64 rng_;
};

/// Copy of only the data that changes between family members (A, B, bounds, x0): this is
/// what "loading the QP" costs in the timings.  Q/R/P are constant and set once.
void loadChangingData(const FamilyQp& src, FamilyQp& dst);

struct QpFamilyStats {
  int N = 0;
  bool warm = false;
  qp::SolverKind solver = qp::SolverKind::ActiveSet;
  int count = 0;
  int solved = 0;
  double median_us = 0, p99_us = 0, max_us = 0, mean_us = 0;
  double iters_mean = 0;
  int iters_max = 0;
  double active_fraction = 0;  ///< QPs with at least one active bound at the optimum
  /// Constrained family: QPs with an active state bound or general row at the optimum.
  double state_active_fraction = 0;
  int infeasible = 0;  ///< QPs reported Infeasible (not timed into the statistics)
};

/// Times `count` QPs of the family (cold: independent draws; warm: 100-step episodes of the
/// receding-horizon sequence, each episode starting from a cold draw that is not timed).
/// Per-QP time = load changing data + solve.  Self-contained (sets up its own solver).
/// QPs reported Infeasible are counted, not timed (the constrained warm sequences contain a few
/// whose x_0 no solver can keep inside the state bounds).
QpFamilyStats runQpFamilyCase(int N, bool warm, qp::SolverKind solver, int count = 2000,
                              std::uint64_t seed = 20240601, bool constrained = false);

}  // namespace ommpc::bench
