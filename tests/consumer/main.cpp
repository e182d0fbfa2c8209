// A downstream project: uses the installed ommpc package through find_package.
#include <cstdio>
#include <ommpc/ommpc.hpp>

int main() {
  using State = ommpc::Product<ommpc::Named<"p", ommpc::R3>, ommpc::Named<"R", ommpc::SO3>>;
  const State m;
  State::Point x = m.identity();
  State::Tangent d;
  d << 1.0, 2.0, 3.0, 0.1, 0.2, 0.3;
  const State::Point y = m.boxplus(x, d);
  const double err = (m.boxminus(y, x) - d).norm();
  std::printf("consumer: |(x ⊞ d) ⊟ x − d| = %.3e\n", err);
  return err < 1e-12 ? 0 : 1;
}
