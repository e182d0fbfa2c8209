#pragma once
/// \file check_flow.hpp
/// Does f mean what the manifold's ⊕ expects? `checkFlow(system, xdot)` compares the motion
/// that a system's flow f gives the state, d/dt ambient(x ⊕ t f(x, u)) at t = 0 (central
/// differences), with the time derivative ẋ of the state's embedding that the user knows from
/// the physics (`xdot(x, u)`, in the layout of State::ambient: R^n the vector, SO(2) (cos θ,
/// sin θ), SO(3) the rotation matrix column-major, S² the unit vector, a surface (x, y, z), a
/// product the components stacked). Each primitive's f has its own meaning (docs/mpc.md): on S²
/// it is a rotation-vector rate ω with q̇ = ω × q, so a flow written as q̇ itself moves q the
/// wrong way, every QP still says Solved and the controller never converges. The check names the
/// component, the sample and what f should be there.
///
///   const auto report = ommpc::checkFlow(pendulum, [](const Point& x, const Input& u) {
///     Eigen::Matrix<double, 6, 1> d;                                  // ambient: (q, ω)
///     d << x.get<"w">().cross(x.get<"q">().vector()), u;                // q̇ = ω × q, ω̇ = u
///     return d;
///   });
///   if (!report.ok) std::cerr << report.message;
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>

#include "ommpc/errors.hpp"
#include "ommpc/manifold/product.hpp"
#include "ommpc/system/system.hpp"

namespace ommpc {

template <System S>
struct FlowCheckOptions {
  int samples = 32;  ///< random (x, u) pairs
  std::uint64_t seed = 1;
  double tolerance = 1e-5;  ///< on |difference| / max(1, |ẋ|), per component
  /// Where to sample (default: State::random, inputs standard normal).
  std::function<typename S::State::Point(std::mt19937_64&)> state;
  std::function<typename S::Input(std::mt19937_64&)> input;
};

struct FlowCheckReport {
  bool ok = true;
  double maxError = 0.0;  ///< the largest relative difference found
  std::string message;    ///< empty when ok
};

namespace detail {

template <class M>
constexpr std::string_view typeNameOf() {
  if constexpr (requires { M::kTypeName; }) {
    return M::kTypeName;
  } else {
    return "manifold";
  }
}
template <class M>
constexpr std::string_view flowMeaningOf() {
  if constexpr (requires { M::kFlowMeaning; }) {
    return M::kFlowMeaning;
  } else {
    return "see the manifold's documentation";
  }
}

/// The relative mismatch of one primitive: the ambient rate of x ⊕ t v / |v|·speed vs `given`.
template <Manifold M, class F, class G>
double flowMismatch(const M& m, const typename M::Point& x, const F& v, const G& given,
                    Eigen::VectorXd& moved) {
  const double h = 1e-6 / std::max(1.0, v.norm());
  const typename M::Flow vp = h * v, vm = -h * v;
  moved = (m.ambient(m.oplus(x, vp)) - m.ambient(m.oplus(x, vm))) / (2.0 * h);
  return (moved - given).norm() / std::max(1.0, given.norm());
}

template <class V>
std::string vecString(const V& v) {
  std::ostringstream os;
  os.precision(4);
  os << '[';
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
  os << ']';
  return os.str();
}

}  // namespace detail

/// See the file comment. `xdot(x, u)` returns ẋ in State::ambient's layout.
template <System S, class Xdot>
FlowCheckReport checkFlow(const S& sys, Xdot&& xdot, const FlowCheckOptions<S>& opt = {}) {
  using M = typename S::State;
  const M& man = sys.manifold();
  std::mt19937_64 rng(opt.seed);
  std::normal_distribution<double> g(0.0, 1.0);
  FlowCheckReport rep;
  for (int k = 0; k < opt.samples && rep.ok; ++k) {
    const typename M::Point x = opt.state ? opt.state(rng) : man.random(rng);
    typename S::Input u;
    if (opt.input) {
      u = opt.input(rng);
    } else {
      for (int j = 0; j < S::kInputDim; ++j) u[j] = g(rng);
    }
    const typename M::Flow f = sys.flow(x, u);
    const Eigen::VectorXd given = xdot(x, u);
    if (given.size() != man.ambient(x).size())
      throw ConfigError("checkFlow: xdot returned " + std::to_string(given.size()) +
                        " numbers; the state's embedding (State::ambient) has " +
                        std::to_string(man.ambient(x).size()));
    Eigen::VectorXd moved;
    const auto check = [&](const auto& mi, const auto& xi, const auto& fi, const auto& gi,
                           std::string_view name, std::string_view type, std::string_view meaning) {
      const double e = detail::flowMismatch(mi, xi, fi, gi, moved);
      rep.maxError = std::max(rep.maxError, e);
      if (rep.ok && !(e <= opt.tolerance)) {
        rep.ok = false;
        std::ostringstream os;
        os << "checkFlow: component '" << name << "' (" << type << ") at sample " << k
           << ": the flow f moves its embedding at " << detail::vecString(moved)
           << ", the given x' is " << detail::vecString(gi) << " (relative difference " << e
           << "); on " << type << " f must be " << meaning;
        rep.message = os.str();
      }
    };
    if constexpr (requires { M::kCount; }) {
      int a = 0;
      detail::forIndex<M::kCount>([&](auto I) {
        using Mi = typename M::template Component<I>;
        const auto& mi = man.template component<I>();
        const auto& xi = x.template get<I>();
        const int na = static_cast<int>(mi.ambient(xi).size());
        const typename Mi::Flow fi = man.template flowSegment<I>(f);
        const Eigen::VectorXd gi = given.segment(a, na);
        std::string name(detail::componentName<Mi>());
        if (name.empty()) name = "#" + std::to_string(I);
        check(mi, xi, fi, gi, name, detail::typeNameOf<Mi>(), detail::flowMeaningOf<Mi>());
        a += na;
      });
    } else {
      check(man, x, f, given, "state", detail::typeNameOf<M>(), detail::flowMeaningOf<M>());
    }
  }
  return rep;
}

/// checkFlow that throws ConfigError with the report's message when f does not match.
template <System S, class Xdot>
void requireFlowMatches(const S& sys, Xdot&& xdot, const FlowCheckOptions<S>& opt = {}) {
  const FlowCheckReport r = checkFlow(sys, std::forward<Xdot>(xdot), opt);
  if (!r.ok) throw ConfigError(r.message);
}

}  // namespace ommpc
