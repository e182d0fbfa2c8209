// `ommpc check`: exercises the manifold layer on random points and prints what it checked.
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

#include "commands.hpp"
#include "ommpc/ommpc.hpp"

namespace ommpc::app {

namespace {

struct Row {
  std::string name;
  double axiom = 0.0, gx = 0.0, gf = 0.0;
};

template <class M>
Row check(const std::string& name, const M& m, int samples, std::mt19937_64& rng) {
  Row r{name};
  std::normal_distribution<double> n(0.0, 0.3);
  for (int i = 0; i < samples; ++i) {
    const auto x = m.random(rng);
    const auto y = m.random(rng);
    const auto d = (0.9 * m.boxminus(y, x)).eval();
    const auto z = m.boxplus(x, d);
    r.axiom = std::max(r.axiom, (m.boxminus(z, x) - d).template lpNorm<Eigen::Infinity>());
    r.axiom = std::max(r.axiom, (m.ambient(m.boxplus(x, m.boxminus(z, x))) - m.ambient(z))
                                    .template lpNorm<Eigen::Infinity>());
    typename M::Flow v(m.flowDim());
    for (int j = 0; j < m.flowDim(); ++j) v[j] = n(rng);
    r.gx = std::max(r.gx, (m.Gx(x, v) - numeric::Gx(m, x, v)).template lpNorm<Eigen::Infinity>());
    r.gf = std::max(r.gf, (m.Gf(x, v) - numeric::Gf(m, x, v)).template lpNorm<Eigen::Infinity>());
  }
  return r;
}

}  // namespace

int runCheck(const CheckOptions& opt) {
  std::mt19937_64 rng(opt.seed);
  const Surface hills(makeHillsSurface(2.0, 12.0, 9.0, FunctionSurface::wholePlane()));
  using Quad = Product<Named<"p", R3>, Named<"v", R3>, Named<"R", SO3>>;
  using Ugv = Product<Named<"p", Surface>, Named<"yaw", SO2>>;
  const Row rows[] = {
      check("R^3", R3(), opt.samples, rng),
      check("SO(2)", SO2(), opt.samples, rng),
      check("SO(3)", SO3(), opt.samples, rng),
      check("S^2", S2(), opt.samples, rng),
      check("surface (hills)", hills, opt.samples, rng),
      check("R3 x R3 x SO(3) (quadrotor)", Quad(), opt.samples, rng),
      check("S x SO(2) (ground vehicle)", Ugv(hills, SO2()), opt.samples, rng),
  };
  const double kAxiomTol = 1e-9, kJacTol = 1e-6;
  std::printf("ommpc %s — manifold layer check, %d random points each (seed %llu)\n",
              kVersionString, opt.samples, opt.seed);
  std::printf(
      "  axioms: max |(x ⊞ δ) ⊟ x − δ| and |x ⊞ (y ⊟ x) − y|;  G_x, G_f: max |analytic − "
      "central difference of eq. (12)|\n\n");
  std::printf("  %-30s %12s %12s %12s  %s\n", "manifold", "axioms", "G_x", "G_f", "result");
  bool ok = true;
  for (const Row& r : rows) {
    const bool pass = r.axiom <= kAxiomTol && r.gx <= kJacTol && r.gf <= kJacTol;
    ok = ok && pass;
    std::printf("  %-30s %12.2e %12.2e %12.2e  %s\n", r.name.c_str(), r.axiom, r.gx, r.gf,
                pass ? "ok" : "FAIL");
  }
  std::printf("\n%s (tolerances: axioms %.0e, Jacobians %.0e)\n",
              ok ? "all checks passed" : "CHECKS FAILED", kAxiomTol, kJacTol);
  return ok ? 0 : 1;
}

}  // namespace ommpc::app
