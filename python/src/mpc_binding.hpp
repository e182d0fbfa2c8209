#pragma once
// OnManifoldMpc<System> as a Python class, shared by the quadrotor and the ground vehicle:
// settings as keyword arguments, step() with the GIL released, the result as NumPy arrays.
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common.hpp"
#include "ommpc/models/instances.hpp"

namespace ommpc::py {

/// One step's result as Python sees it (arrays are views into this object: no copy on access).
struct StepResult {
  Eigen::VectorXd u;  ///< the command (m,)
  const char* status = "InvalidInput";
  const char* message = "";
  bool fallback = false;
  int iterations = 0, sqpIterations = 0;
  std::int64_t linearizeNs = 0, buildNs = 0, solveNs = 0, totalNs = 0;
  RowMatrix predicted;  ///< (N + 1, state size): x^d_k [+] dx_k
  RowMatrix plan;       ///< (N, m): u^d_k + du_k
};

void bindStepResult(pyb::module_& m);  // in mpc_quadrotor.cpp

/// The keyword arguments of the controller (None: the C++ default).
struct MpcKwargs {
  int horizon = 8;
  double dt = 0.01;
  pyb::object Q, R, P, uMin, uMax, uRateMax;
  std::string defect = "exact", jacobians = "best", discretization = "euler",
              linearizeAbout = "reference", solver = "auto";
  bool warmStart = true;
  int sqpIterations = 1;
  double sqpTimeBudget = std::numeric_limits<double>::infinity();
  bool sqpLineSearch = true;
  double sqpTolerance = 1e-6;
  int solverMaxIterations = 100;
  double solverTolerance = 1e-9;
  int maxHorizon = 10000;
};

/// The choice `value` among `names` (ConfigError listing them otherwise).
int pickName(const std::string& key, const std::string& value,
             std::initializer_list<const char*> names);

template <class S>
typename OnManifoldMpc<S>::Settings makeSettings(const MpcKwargs& k) {
  using Mpc = OnManifoldMpc<S>;
  constexpr int n = Mpc::n, m = Mpc::m;
  typename Mpc::Settings s;
  s.horizon = k.horizon;
  s.maxHorizon = k.maxHorizon;
  s.dt = k.dt;
  if (!k.Q.is_none()) s.Q = weightArg(k.Q, "Q", n);
  if (!k.R.is_none()) s.R = weightArg(k.R, "R", m);
  if (!k.P.is_none()) s.P = weightArg(k.P, "P", n);
  DArray h;
  if (!k.uMin.is_none()) s.uMin = vectorArg(k.uMin, "u_min", m, h);
  if (!k.uMax.is_none()) s.uMax = vectorArg(k.uMax, "u_max", m, h);
  if (!k.uRateMax.is_none()) s.uRateMax = vectorArg(k.uRateMax, "u_rate_max", m, h);
  s.defect = pickName("defect", k.defect, {"off", "exact"}) == 0 ? DefectHandling::Off
                                                                 : DefectHandling::Exact;
  s.jacobians = static_cast<JacobianMethod>(
      pickName("jacobians", k.jacobians, {"best", "analytic", "autodiff", "numeric"}));
  s.discretization = pickName("discretization", k.discretization, {"euler", "midpoint"}) == 0
                         ? Discretization::Euler
                         : Discretization::Midpoint;
  s.linearizeAbout = pickName("linearize_about", k.linearizeAbout, {"reference", "plan"}) == 0
                         ? LinearizeAbout::Reference
                         : LinearizeAbout::Plan;
  s.solver.kind = static_cast<qp::SolverKind>(
      pickName("solver", k.solver, {"interior-point", "active-set", "auto"}));
  s.solver.maxIterations = k.solverMaxIterations;
  s.solver.tolerance = k.solverTolerance;
  s.warmStart = k.warmStart;
  s.sqp.maxIterations = k.sqpIterations;
  s.sqp.timeBudget = k.sqpTimeBudget;
  s.sqp.lineSearch = k.sqpLineSearch;
  s.sqp.tolerance = k.sqpTolerance;
  return s;
}

/// Conversion of the points of S to flat rows: Traits::kSize, Traits::from(ctrl, data, what),
/// Traits::to(point, data).
template <class S, class Traits>
class MpcWrapper {
 public:
  using Mpc = OnManifoldMpc<S>;
  using Point = typename Mpc::Point;
  using Input = typename Mpc::Input;
  static constexpr int kSize = Traits::kSize;
  static constexpr int m = Mpc::m;

  MpcWrapper(S system, const typename Mpc::Settings& s)
      : mpc_(std::make_unique<Mpc>(std::move(system), s)),
        xd_(s.horizon + 1, mpc_->system().manifold().identity()),
        ud_(s.horizon, Input::Zero()) {}

  const Mpc& mpc() const { return *mpc_; }
  int horizon() const { return mpc_->horizon(); }

  /// step(x, xd, ud): xd (>= N + 1, kSize), ud (>= N, m).
  std::unique_ptr<StepResult> step(ArrayLike x, ArrayLike xd, ArrayLike ud) {
    const int N = horizon();
    DArray hx, hxd, hud;
    const auto xv = vectorArg(x, "x", kSize, hx);
    const ConstRowMap xdm = matrixArg(xd, "xd", -1, kSize, hxd, N + 1);
    const ConstRowMap udm = matrixArg(ud, "ud", -1, m, hud, N);
    const auto lock = lockWithoutGil();
    const Point x0 = Traits::from(mpc_->system(), xv.data(), "x");
    for (int k = 0; k <= N; ++k) xd_[k] = Traits::from(mpc_->system(), xdm.row(k).data(), "xd");
    for (int k = 0; k < N; ++k) ud_[k] = udm.row(k).transpose();
    const typename Mpc::Result* r;
    {
      pyb::gil_scoped_release release;
      r = &mpc_->step(x0, std::span<const Point>(xd_), std::span<const Input>(ud_));
    }
    return convert(*r);
  }

  /// step with a reference object sampled at t + k dt (the C++ callable step).
  template <class Ref>
  std::unique_ptr<StepResult> stepReference(ArrayLike x, double t, const Ref& ref) {
    DArray hx;
    const auto xv = vectorArg(x, "x", kSize, hx);
    const auto lock = lockWithoutGil();
    const Point x0 = Traits::from(mpc_->system(), xv.data(), "x");
    const typename Mpc::Result* r;
    {
      pyb::gil_scoped_release release;
      r = &mpc_->step(x0, t, ref);
    }
    return convert(*r);
  }

  void reset() {
    const auto lock = lockWithoutGil();
    mpc_->reset();
  }
  void setPreviousInput(ArrayLike u) {
    DArray h;
    const Input uu = vectorArg(u, "u", m, h);
    const auto lock = lockWithoutGil();
    mpc_->setPreviousInput(uu);
  }

 private:
  // The controller's lock, taken with the GIL released (and the GIL taken back after it): a
  // thread that waited for the lock while holding the GIL would block the thread that holds
  // the lock and wants the GIL back at the end of its solve (a deadlock).
  std::unique_lock<std::mutex> lockWithoutGil() {
    pyb::gil_scoped_release release;
    return std::unique_lock<std::mutex>(mutex_);
  }

  std::unique_ptr<StepResult> convert(const typename Mpc::Result& r) const {
    const int N = horizon();
    auto out = std::make_unique<StepResult>();
    out->u = r.u;
    out->status = qp::toString(r.status);
    out->message = r.message;
    out->fallback = r.fallback;
    out->iterations = r.iterations;
    out->sqpIterations = r.sqpIterations;
    out->linearizeNs = r.timing.linearizeNs;
    out->buildNs = r.timing.buildNs;
    out->solveNs = r.timing.solveNs;
    out->totalNs = r.timing.totalNs;
    out->predicted.resize(N + 1, kSize);
    for (int k = 0; k <= N; ++k) Traits::to(r.predicted[k], out->predicted.row(k).data());
    out->plan.resize(N, m);
    for (int k = 0; k < N; ++k) out->plan.row(k) = r.plan[k].transpose();
    return out;
  }

  std::unique_ptr<Mpc> mpc_;
  std::vector<Point> xd_;
  std::vector<Input> ud_;
  std::mutex mutex_;  // a controller is stepped by one thread at a time (the GIL is released)
};

/// The keyword arguments every controller class takes, after the system.
#define OMMPC_PY_MPC_KWARGS(defQ, defR, defP, defUMin, defUMax)                                    \
  pyb::kw_only(), pyb::arg("horizon") = 8, pyb::arg("dt") = 0.01, pyb::arg("Q") = defQ,            \
                  pyb::arg("R") = defR, pyb::arg("P") = defP, pyb::arg("u_min") = defUMin,         \
                  pyb::arg("u_max") = defUMax, pyb::arg("u_rate_max") = pyb::none(),               \
                  pyb::arg("defect") = "exact", pyb::arg("jacobians") = "best",                    \
                  pyb::arg("discretization") = "euler", pyb::arg("linearize_about") = "reference", \
                  pyb::arg("solver") = "auto", pyb::arg("warm_start") = true,                      \
                  pyb::arg("sqp_iterations") = 1,                                                  \
                  pyb::arg("sqp_time_budget") = std::numeric_limits<double>::infinity(),           \
                  pyb::arg("sqp_line_search") = true, pyb::arg("sqp_tolerance") = 1e-6,            \
                  pyb::arg("solver_max_iterations") = 100, pyb::arg("solver_tolerance") = 1e-9,    \
                  pyb::arg("max_horizon") = 10000

/// The MpcKwargs of the arguments above, in that order (after the system).
#define OMMPC_PY_MPC_PARAMS                                                                       \
  int horizon, double dt, pyb::object Q, pyb::object R, pyb::object P, pyb::object uMin,          \
      pyb::object uMax, pyb::object uRateMax, std::string defect, std::string jacobians,          \
      std::string discretization, std::string linearizeAbout, std::string solver, bool warmStart, \
      int sqpIterations, double sqpTimeBudget, bool sqpLineSearch, double sqpTolerance,           \
      int solverMaxIterations, double solverTolerance, int maxHorizon
#define OMMPC_PY_MPC_COLLECT                                                                       \
  MpcKwargs {                                                                                      \
    horizon, dt, Q, R, P, uMin, uMax, uRateMax, defect, jacobians, discretization, linearizeAbout, \
        solver, warmStart, sqpIterations, sqpTimeBudget, sqpLineSearch, sqpTolerance,              \
        solverMaxIterations, solverTolerance, maxHorizon                                           \
  }

extern const char* const kMpcDoc;

}  // namespace ommpc::py
