// Waypoint CSV through the minimum-snap trajectory (reference::parseMinSnapCsv).
#include "fuzz_common.hpp"
#include "ommpc/reference/min_snap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ommpc_fuzz::expectOnlyOmmpcErrors([&] {
    const auto t = ommpc::reference::parseMinSnapCsv(ommpc_fuzz::asText(data, size), "fuzz.csv");
    for (int k = 0; k <= 4; ++k) (void)t->evaluate(t->duration() * k / 4.0);
  });
}
