// EXPECT: SystemFlowHasStateFlowDim
// A flow of 3 numbers for a state whose flow has 6 (S² × R³): the System concept names the
// failed part instead of an error deep inside Eigen.
#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/manifold/s2.hpp"
#include "ommpc/system/system.hpp"

struct ShortFlow {
  using State = ommpc::Product<ommpc::Named<"q", ommpc::S2>, ommpc::Named<"w", ommpc::R3>>;
  using Input = Eigen::Vector3d;
  static constexpr int kInputDim = 3;
  State M;
  const State& manifold() const { return M; }
  Eigen::Vector3d flow(const State::Point& x, const Input&) const { return x.get<"w">(); }
};

static_assert(ommpc::System<ShortFlow>);
int main() {}
