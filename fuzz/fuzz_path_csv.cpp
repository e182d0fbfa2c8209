// Ground-vehicle path CSV (reference::parsePathCsv), then a few evaluations along it.
#include "fuzz_common.hpp"
#include "ommpc/reference/path2d.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ommpc_fuzz::expectOnlyOmmpcErrors([&] {
    const auto p = ommpc::reference::parsePathCsv(ommpc_fuzz::asText(data, size), "fuzz.csv");
    for (int k = 0; k <= 4; ++k) (void)p->evaluate(p->length() * k / 4.0);
  });
}
