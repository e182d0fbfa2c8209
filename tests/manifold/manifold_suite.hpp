#pragma once
// The generic manifold test suite: every primitive and product gets these checks by adding a
// Case type (see docs/adding-a-manifold.md). A Case provides
//   using M = <manifold type>;
//   static M make();                                     // the manifold under test
//   static std::vector<std::pair<Point, Tangent>> boundary(const M&, std::mt19937_64&);
//                                                        // (x, δ) pairs near the chart's edge
//   static constexpr double kBoundaryTol;                // axiom tolerance there
#include <gtest/gtest.h>

#include <ommpc/manifold/manifold.hpp>
#include <random>
#include <vector>

namespace ommpc::testing {

inline constexpr double kAxiomTol = 1e-12;
inline constexpr double kJacobianTol = 1e-6;

// Compare points through their embedding, independently of ⊟.
template <class M>
double ambientDistance(const M& m, const typename M::Point& a, const typename M::Point& b) {
  return (m.ambient(a) - m.ambient(b)).template lpNorm<Eigen::Infinity>();
}

// A tangent vector inside the chart at x: a random fraction of the way to a random point.
template <class M>
typename M::Tangent randomTangent(const M& m, const typename M::Point& x, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (;;) {
    const typename M::Tangent d = u(rng) * m.boxminus(m.random(rng), x);
    // Stay strictly inside the injectivity radius of every component (|δ| < π for rotations).
    if (d.norm() < 0.999 * m.chartRadius()) return d;
  }
}

template <class M>
typename M::Flow randomFlow(const M& m, std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  typename M::Flow v(m.flowDim());
  for (int i = 0; i < m.flowDim(); ++i) v[i] = n(rng);
  return v;
}

// Scale a flow so that x ⊕ v stays in the domain (surfaces): halve until ⊕ does not throw.
template <class M>
typename M::Flow admissibleFlow(const M& m, const typename M::Point& x, typename M::Flow v) {
  for (int i = 0; i < 60; ++i) {
    try {
      const double h = 1e-5;
      const typename M::Flow e = M::Flow::Constant(m.flowDim(), h);
      (void)m.oplus(x, (v * (1.0 + h) + e).eval());
      (void)m.oplus(x, (v * (1.0 + h) - e).eval());
      return v;
    } catch (const DomainError&) {
      v *= 0.5;
    }
  }
  return v * 0.0;
}

template <class Case>
class ManifoldSuite : public ::testing::Test {
 protected:
  using M = typename Case::M;
  using Point = typename M::Point;
  using Tangent = typename M::Tangent;
  using Flow = typename M::Flow;
  M m = Case::make();
  std::mt19937_64 rng{20261213};

  void expectAxioms(const Point& x, const Tangent& d, double tol) {
    SCOPED_TRACE(::testing::Message() << "delta = " << d.transpose());
    const Point z = m.boxplus(x, d);
    m.validate(z);
    // (x ⊞ δ) ⊟ x = δ
    EXPECT_LE((m.boxminus(z, x) - d).template lpNorm<Eigen::Infinity>(), tol);
    // x ⊞ (y ⊟ x) = y with y = x ⊞ δ
    EXPECT_LE(ambientDistance(m, m.boxplus(x, m.boxminus(z, x)), z), tol);
  }

  void expectJacobians(const Point& x, const Flow& v) {
    SCOPED_TRACE(::testing::Message() << "v = " << v.transpose());
    const auto Gx = m.Gx(x, v);
    const auto Gf = m.Gf(x, v);
    ASSERT_EQ(Gx.rows(), m.dim());
    ASSERT_EQ(Gx.cols(), m.dim());
    ASSERT_EQ(Gf.rows(), m.dim());
    ASSERT_EQ(Gf.cols(), m.flowDim());
    // Relative to the size of the Jacobian (finite differences err in proportion to it).
    const double sx = 1.0 + Gx.template lpNorm<Eigen::Infinity>();
    const double sf = 1.0 + Gf.template lpNorm<Eigen::Infinity>();
    EXPECT_LE((Gx - numeric::Gx(m, x, v)).template lpNorm<Eigen::Infinity>(), kJacobianTol * sx);
    EXPECT_LE((Gf - numeric::Gf(m, x, v)).template lpNorm<Eigen::Infinity>(), kJacobianTol * sf);
  }
};

TYPED_TEST_SUITE_P(ManifoldSuite);

TYPED_TEST_P(ManifoldSuite, DimensionsAreConsistent) {
  const auto& m = this->m;
  if (TypeParam::M::kDim != Eigen::Dynamic) {
    EXPECT_EQ(m.dim(), TypeParam::M::kDim);
  }
  if (TypeParam::M::kFlowDim != Eigen::Dynamic) {
    EXPECT_EQ(m.flowDim(), TypeParam::M::kFlowDim);
  }
  const auto x = m.identity();
  EXPECT_EQ(m.boxminus(x, x).size(), m.dim());
  EXPECT_EQ(m.Gf(x, TypeParam::M::Flow::Zero(m.flowDim())).cols(), m.flowDim());
}

TYPED_TEST_P(ManifoldSuite, ZeroIsIdentityOfBoxplus) {
  using Tangent = typename TypeParam::M::Tangent;
  auto& m = this->m;
  std::vector<typename TypeParam::M::Point> xs{m.identity()};
  for (int i = 0; i < 200; ++i) xs.push_back(m.random(this->rng));
  for (const auto& x : xs) {
    EXPECT_LE(ambientDistance(m, m.boxplus(x, Tangent::Zero(m.dim())), x), kAxiomTol);
    EXPECT_LE(m.boxminus(x, x).template lpNorm<Eigen::Infinity>(), kAxiomTol);
  }
}

TYPED_TEST_P(ManifoldSuite, AxiomsAtIdentity) {
  auto& m = this->m;
  const auto x = m.identity();
  for (int i = 0; i < 100; ++i) this->expectAxioms(x, randomTangent(m, x, this->rng), kAxiomTol);
}

TYPED_TEST_P(ManifoldSuite, AxiomsNearIdentity) {
  auto& m = this->m;
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const auto x = i == 0 ? m.identity() : m.random(this->rng);
    typename TypeParam::M::Tangent d(m.dim());
    for (int j = 0; j < m.dim(); ++j) d[j] = 1e-8 * n(this->rng);
    this->expectAxioms(x, d, kAxiomTol);
  }
}

TYPED_TEST_P(ManifoldSuite, AxiomsAtRandomPoints) {
  auto& m = this->m;
  for (int i = 0; i < 300; ++i) {
    const auto x = m.random(this->rng);
    this->expectAxioms(x, randomTangent(m, x, this->rng), kAxiomTol);
    // x ⊞ (y ⊟ x) = y for an independent random y (inside the chart at x)
    const auto y = m.random(this->rng);
    const auto d = m.boxminus(y, x);
    if (d.norm() < 0.999 * m.chartRadius()) {
      EXPECT_LE(ambientDistance(m, m.boxplus(x, d), y), 1e-10) << "d = " << d.transpose();
    }
  }
}

TYPED_TEST_P(ManifoldSuite, AxiomsNearChartBoundary) {
  auto& m = this->m;
  const auto cases = TypeParam::boundary(m, this->rng);
  ASSERT_FALSE(cases.empty());
  for (const auto& [x, d] : cases) this->expectAxioms(x, d, TypeParam::kBoundaryTol);
}

TYPED_TEST_P(ManifoldSuite, GxGfMatchFiniteDifferences) {
  auto& m = this->m;
  using Flow = typename TypeParam::M::Flow;
  // At the identity with zero, tiny and moderate flows.
  const auto x0 = m.identity();
  this->expectJacobians(x0, Flow::Zero(m.flowDim()));
  this->expectJacobians(x0, admissibleFlow(m, x0, randomFlow(m, this->rng, 1e-8)));
  for (int i = 0; i < 300; ++i) {
    const auto x = m.random(this->rng);
    const double scale = i % 3 == 0 ? 1e-8 : (i % 3 == 1 ? 0.05 : 0.8);
    this->expectJacobians(x, admissibleFlow(m, x, randomFlow(m, this->rng, scale)));
  }
}

TYPED_TEST_P(ManifoldSuite, BoxplusJacobianMatchesFiniteDifferences) {
  auto& m = this->m;
  for (int i = 0; i < 200; ++i) {
    const auto x = i == 0 ? m.identity() : m.random(this->rng);
    const typename TypeParam::M::Tangent d = 0.9 * randomTangent(m, x, this->rng);
    Eigen::Matrix<double, TypeParam::M::kDim, TypeParam::M::kDim> Jd(m.dim(), m.dim());
    (void)m.boxplus(x, d, &Jd);
    EXPECT_LE((Jd - numeric::boxplusJacobian(m, x, d)).template lpNorm<Eigen::Infinity>(),
              kJacobianTol)
        << "d = " << d.transpose();
  }
}

// T = ∂((y ⊞ ε) ⊟ x)/∂ε at y = x ⊞ d against central differences of ⊟ itself (the Gauss–Newton
// cost Jacobian of the iterated MPC and the chart transport of the defect).
TYPED_TEST_P(ManifoldSuite, BoxminusJacobianMatchesFiniteDifferences) {
  auto& m = this->m;
  using Tangent = typename TypeParam::M::Tangent;
  constexpr int n = TypeParam::M::kDim;
  for (int i = 0; i < 200; ++i) {
    const auto x = i == 0 ? m.identity() : m.random(this->rng);
    const Tangent d =
        i == 1 ? Tangent(Tangent::Zero(m.dim())) : Tangent(0.9 * randomTangent(m, x, this->rng));
    const auto y = m.boxplus(x, d);
    Eigen::Matrix<double, n, n> T(m.dim(), m.dim());
    boxminusJacobian(m, x, d, T);
    Eigen::Matrix<double, n, n> Tfd(m.dim(), m.dim());
    const double h = 1e-6;
    for (int j = 0; j < m.dim(); ++j) {
      Tangent e = Tangent::Zero(m.dim());
      e[j] = h;
      Tfd.col(j) =
          (m.boxminus(m.boxplus(y, e), x) - m.boxminus(m.boxplus(y, (-e).eval()), x)) / (2.0 * h);
    }
    EXPECT_LE((T - Tfd).template lpNorm<Eigen::Infinity>(), kJacobianTol)
        << "d = " << d.transpose();
  }
}

TYPED_TEST_P(ManifoldSuite, RandomPointsAreValid) {
  auto& m = this->m;
  for (int i = 0; i < 100; ++i) EXPECT_NO_THROW(m.validate(m.random(this->rng)));
}

TYPED_TEST_P(ManifoldSuite, NonFiniteTangentIsRejected) {
  auto& m = this->m;
  const auto x = m.identity();
  typename TypeParam::M::Tangent d = TypeParam::M::Tangent::Zero(m.dim());
  d[m.dim() - 1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)m.boxplus(x, d), NonFiniteError);
  typename TypeParam::M::Flow v = TypeParam::M::Flow::Zero(m.flowDim());
  v[0] = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)m.oplus(x, v), NonFiniteError);
}

REGISTER_TYPED_TEST_SUITE_P(ManifoldSuite, DimensionsAreConsistent, ZeroIsIdentityOfBoxplus,
                            AxiomsAtIdentity, AxiomsNearIdentity, AxiomsAtRandomPoints,
                            AxiomsNearChartBoundary, GxGfMatchFiniteDifferences,
                            BoxplusJacobianMatchesFiniteDifferences,
                            BoxminusJacobianMatchesFiniteDifferences, RandomPointsAreValid,
                            NonFiniteTangentIsRejected);

// Helpers for Case::boundary: tangents of norm r in random directions at random points.
template <class M>
std::vector<std::pair<typename M::Point, typename M::Tangent>> shellTangents(const M& m,
                                                                             std::mt19937_64& rng,
                                                                             double r, int count) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<std::pair<typename M::Point, typename M::Tangent>> out;
  for (int i = 0; i < count; ++i) {
    typename M::Tangent d(m.dim());
    for (int j = 0; j < m.dim(); ++j) d[j] = n(rng);
    out.emplace_back(i == 0 ? m.identity() : m.random(rng), r * d.normalized());
  }
  return out;
}

}  // namespace ommpc::testing
