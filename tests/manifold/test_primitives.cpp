// The generic manifold suite on every primitive.
#include "manifold/cases.hpp"

namespace ommpc::testing {
using Primitives = ::testing::Types<R3Case, RXCase, SO2Case, SO3Case, S2Case, HillsCase, SteepCase>;
INSTANTIATE_TYPED_TEST_SUITE_P(Primitive, ManifoldSuite, Primitives);
}  // namespace ommpc::testing
