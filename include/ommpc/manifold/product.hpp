#pragma once
/// \file product.hpp
/// Cartesian products of manifolds (paper eq. 3): ⊞, ⊟ and ⊕ act component-wise on stacked
/// tangent and flow vectors; G_x and G_f are block diagonal.
///
///   using QuadrotorState = Product<Named<"p", R3>, Named<"v", R3>, Named<"R", SO3>>;
///   QuadrotorState M;
///   QuadrotorState::Point x = M.identity();
///   x.get<"R">() = Rotation::exp(w);             // by name
///   auto& p = x.get<0>();                        // or by index
///   auto dR = M.segment<"R">(dx);                // the R block of a tangent vector, no offsets
///
/// Components are stored in the order given; tangent vectors stack the components' tangents in
/// that order, flow vectors their flows.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <string_view>
#include <tuple>
#include <utility>

#include "ommpc/manifold/concepts.hpp"

namespace ommpc {

/// A compile-time string usable as a template argument: Named<"R", SO3>.
template <std::size_t N>
struct FixedString {
  char value[N]{};
  constexpr FixedString(const char (&s)[N]) { std::copy_n(s, N, value); }  // NOLINT: implicit
  constexpr std::string_view view() const { return std::string_view(value, N - 1); }
};

/// A manifold M whose component in a product is reachable by name.
template <FixedString Name, class M>
struct Named : M {
  using Base = M;
  static constexpr std::string_view kName = Name.view();
  using M::M;
  Named() = default;
  Named(const M& m) : M(m) {}  // NOLINT: implicit on purpose
};

namespace detail {
template <class M>
constexpr std::string_view componentName() {
  if constexpr (requires { M::kName; }) {
    return M::kName;
  } else {
    return std::string_view();
  }
}
template <class... Ms>
constexpr std::size_t indexOfName(std::string_view name) {
  constexpr std::array<std::string_view, sizeof...(Ms)> names{componentName<Ms>()...};
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  return sizeof...(Ms);
}
template <class... Ms>
constexpr bool namesUnique() {
  constexpr std::array<std::string_view, sizeof...(Ms)> names{componentName<Ms>()...};
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = i + 1; j < names.size(); ++j)
      if (!names[i].empty() && names[i] == names[j]) return false;
  return true;
}
constexpr int sumDims(std::initializer_list<int> dims) {
  int s = 0;
  for (int d : dims) {
    if (d == Eigen::Dynamic) return Eigen::Dynamic;
    s += d;
  }
  return s;
}
template <std::size_t K, class F>
constexpr void forIndex(F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (f(std::integral_constant<std::size_t, I>{}), ...);
  }
  (std::make_index_sequence<K>{});
}
}  // namespace detail

/// A point of a product manifold: a tuple of component points.
template <class... Ms>
class ProductPoint {
 public:
  using Tuple = std::tuple<typename Ms::Point...>;
  ProductPoint() = default;
  explicit ProductPoint(typename Ms::Point... parts) : parts_(std::move(parts)...) {}

  template <std::size_t I>
  auto& get() {
    return std::get<I>(parts_);
  }
  template <std::size_t I>
  const auto& get() const {
    return std::get<I>(parts_);
  }
  template <FixedString Name>
  auto& get() {
    return std::get<index<Name>()>(parts_);
  }
  template <FixedString Name>
  const auto& get() const {
    return std::get<index<Name>()>(parts_);
  }
  const Tuple& tuple() const { return parts_; }
  Tuple& tuple() { return parts_; }

 private:
  template <FixedString Name>
  static constexpr std::size_t index() {
    constexpr std::size_t i = detail::indexOfName<Ms...>(Name.view());
    static_assert(i < sizeof...(Ms), "no component with this name in the product");
    return i;
  }
  Tuple parts_;
};

template <Manifold... Ms>
class Product {
  static_assert(sizeof...(Ms) >= 1, "a product needs at least one component");
  static_assert(detail::namesUnique<Ms...>(), "component names of a product must be unique");

 public:
  static constexpr std::size_t kCount = sizeof...(Ms);
  static constexpr int kDim = detail::sumDims({Ms::kDim...});
  static constexpr int kFlowDim = detail::sumDims({Ms::kFlowDim...});
  static constexpr int kAmbientDim = detail::sumDims({Ms::kAmbientDim...});
  static constexpr bool kFixed =
      kDim != Eigen::Dynamic && kFlowDim != Eigen::Dynamic && kAmbientDim != Eigen::Dynamic;
  using Point = ProductPoint<Ms...>;
  using Tangent = Eigen::Matrix<double, kDim, 1>;
  using Flow = Eigen::Matrix<double, kFlowDim, 1>;
  using Ambient = Eigen::Matrix<double, kAmbientDim, 1>;
  using JacobianX = Eigen::Matrix<double, kDim, kDim>;
  using JacobianF = Eigen::Matrix<double, kDim, kFlowDim>;
  template <std::size_t I>
  using Component = std::tuple_element_t<I, std::tuple<Ms...>>;

  Product() requires(std::default_initializable<Ms>&&...) { computeOffsets(); }
  explicit Product(Ms... ms) : parts_(std::move(ms)...) { computeOffsets(); }

  /// Index of the component called Name (compile-time error if there is none).
  template <FixedString Name>
  static constexpr std::size_t indexOf() {
    constexpr std::size_t i = detail::indexOfName<Ms...>(Name.view());
    static_assert(i < kCount, "no component with this name in the product");
    return i;
  }

  template <std::size_t I>
  const Component<I>& component() const {
    return std::get<I>(parts_);
  }
  template <FixedString Name>
  const Component<indexOf<Name>()>& component() const {
    return std::get<indexOf<Name>()>(parts_);
  }

  int dim() const { return off_[kCount]; }
  int flowDim() const { return foff_[kCount]; }
  double chartRadius() const {
    double r = std::numeric_limits<double>::infinity();
    detail::forIndex<kCount>([&](auto I) { r = std::min(r, std::get<I>(parts_).chartRadius()); });
    return r;
  }
  /// Offset of component I in a tangent vector, and in a flow vector.
  template <std::size_t I>
  int tangentOffset() const {
    return off_[I];
  }
  template <std::size_t I>
  int flowOffset() const {
    return foff_[I];
  }

  /// The block of a tangent vector that belongs to component I (or Name); a writable view.
  template <std::size_t I, class V>
  auto segment(V&& v) const {
    constexpr int n = Component<I>::kDim;
    if constexpr (n == Eigen::Dynamic) {
      return v.segment(off_[I], std::get<I>(parts_).dim());
    } else {
      return v.template segment<n>(off_[I]);
    }
  }
  template <FixedString Name, class V>
  auto segment(V&& v) const {
    return segment<indexOf<Name>()>(std::forward<V>(v));
  }
  /// The block of a flow vector that belongs to component I (or Name).
  template <std::size_t I, class V>
  auto flowSegment(V&& v) const {
    constexpr int l = Component<I>::kFlowDim;
    if constexpr (l == Eigen::Dynamic) {
      return v.segment(foff_[I], std::get<I>(parts_).flowDim());
    } else {
      return v.template segment<l>(foff_[I]);
    }
  }
  template <FixedString Name, class V>
  auto flowSegment(V&& v) const {
    return flowSegment<indexOf<Name>()>(std::forward<V>(v));
  }

  /// Block (component I rows, component J columns) of a matrix laid out by tangent (rows) and
  /// tangent or flow (columns, `flowCols`) offsets; fixed-size when the components are.
  template <std::size_t I, std::size_t J, bool flowCols, class Mat>
  auto block(Mat& G) const {
    constexpr int r = Component<I>::kDim;
    constexpr int c = flowCols ? Component<J>::kFlowDim : Component<J>::kDim;
    const int col = flowCols ? foff_[J] : off_[J];
    if constexpr (r == Eigen::Dynamic || c == Eigen::Dynamic) {
      const auto& mj = std::get<J>(parts_);
      return G.block(off_[I], col, std::get<I>(parts_).dim(), flowCols ? mj.flowDim() : mj.dim());
    } else {
      return G.template block<r, c>(off_[I], col);
    }
  }

  Point identity() const {
    Point x;
    detail::forIndex<kCount>([&](auto I) { x.template get<I>() = std::get<I>(parts_).identity(); });
    return x;
  }
  template <class Rng>
  Point random(Rng& rng) const {
    Point x;
    detail::forIndex<kCount>(
        [&](auto I) { x.template get<I>() = std::get<I>(parts_).random(rng); });
    return x;
  }

  /// Component-wise ⊞; the optional J_delta is block diagonal.
  Point boxplus(const Point& x, const Tangent& d, JacobianX* J_delta = nullptr) const {
    Point y;
    if (J_delta) J_delta->setZero(dim(), dim());
    detail::forIndex<kCount>([&](auto I) {
      const auto& m = std::get<I>(parts_);
      if (J_delta) {
        using Mi = Component<I>;
        Eigen::Matrix<double, Mi::kDim, Mi::kDim> J(m.dim(), m.dim());
        y.template get<I>() = m.boxplus(x.template get<I>(), segment<I>(d), &J);
        block<I, I, false>(*J_delta) = J;
      } else {
        y.template get<I>() = m.boxplus(x.template get<I>(), segment<I>(d));
      }
    });
    return y;
  }
  Tangent boxminus(const Point& y, const Point& x) const {
    Tangent d(dim());
    detail::forIndex<kCount>([&](auto I) {
      segment<I>(d) = std::get<I>(parts_).boxminus(y.template get<I>(), x.template get<I>());
    });
    return d;
  }
  Point oplus(const Point& x, const Flow& v) const {
    Point y;
    detail::forIndex<kCount>([&](auto I) {
      y.template get<I>() = std::get<I>(parts_).oplus(x.template get<I>(), flowSegment<I>(v));
    });
    return y;
  }
  /// x ⊞ δ and x ⊕ v for a generic scalar (HasGenericBoxplus): a std::tuple of the components'
  /// generic forms, e.g. `const auto [p, v, R] = M.boxplusT(x, dx);` in a flowLocal.
  template <class T>
  auto boxplusT(const Point& x, const Eigen::Matrix<T, kDim, 1>& d) const {
    return genericParts<false, T>(x, d, [](const auto& m, const auto& xi, const auto& di) {
      return m.template boxplusT<T>(xi, di);
    });
  }
  template <class T>
  auto oplusT(const Point& x, const Eigen::Matrix<T, kFlowDim, 1>& v) const {
    return genericParts<true, T>(x, v, [](const auto& m, const auto& xi, const auto& vi) {
      return m.template oplusT<T>(xi, vi);
    });
  }
  JacobianX Gx(const Point& x, const Flow& v) const {
    JacobianX G = JacobianX::Zero(dim(), dim());
    detail::forIndex<kCount>([&](auto I) {
      block<I, I, false>(G) = std::get<I>(parts_).Gx(x.template get<I>(), flowSegment<I>(v));
    });
    return G;
  }
  JacobianF Gf(const Point& x, const Flow& v) const {
    JacobianF G = JacobianF::Zero(dim(), flowDim());
    detail::forIndex<kCount>([&](auto I) {
      block<I, I, true>(G) = std::get<I>(parts_).Gf(x.template get<I>(), flowSegment<I>(v));
    });
    return G;
  }
  Ambient ambient(const Point& x) const {
    Ambient a(aoff_[kCount]);
    detail::forIndex<kCount>([&](auto I) {
      constexpr int na = Component<I>::kAmbientDim;
      const auto ai = std::get<I>(parts_).ambient(x.template get<I>());
      if constexpr (na == Eigen::Dynamic) {
        a.segment(aoff_[I], ai.size()) = ai;
      } else {
        a.template segment<na>(aoff_[I]) = ai;
      }
    });
    return a;
  }
  void validate(const Point& x) const {
    detail::forIndex<kCount>([&](auto I) { std::get<I>(parts_).validate(x.template get<I>()); });
  }

 private:
  template <bool Flow, std::size_t I, class T, class V>
  auto part(const V& d) const {
    if constexpr (Flow) {
      return Eigen::Matrix<T, Component<I>::kFlowDim, 1>(flowSegment<I>(d));
    } else {
      return Eigen::Matrix<T, Component<I>::kDim, 1>(segment<I>(d));
    }
  }
  template <bool Flow, class T, class V, class F>
  auto genericParts(const Point& x, const V& d, F&& f) const {
    return [&]<std::size_t... I>(std::index_sequence<I...>) {
      return std::make_tuple(f(std::get<I>(parts_), x.template get<I>(), part<Flow, I, T>(d))...);
    }
    (std::make_index_sequence<kCount>{});
  }
  void computeOffsets() {
    off_[0] = foff_[0] = aoff_[0] = 0;
    detail::forIndex<kCount>([&](auto I) {
      const auto& m = std::get<I>(parts_);
      off_[I + 1] = off_[I] + m.dim();
      foff_[I + 1] = foff_[I] + m.flowDim();
      aoff_[I + 1] = aoff_[I] + static_cast<int>(m.ambient(m.identity()).size());
    });
  }
  std::tuple<Ms...> parts_;
  std::array<int, kCount + 1> off_{}, foff_{}, aoff_{};
};

}  // namespace ommpc
