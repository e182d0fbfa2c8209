// PGM heightmap (surfaces::parseElevationPgm) and the spline surface built on it.
#include "fuzz_common.hpp"
#include "ommpc/surfaces/grid.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ommpc_fuzz::expectOnlyOmmpcErrors([&] {
    ommpc::surfaces::PgmOptions o;
    ommpc::surfaces::GridSurface s(
        ommpc::surfaces::parseElevationPgm(ommpc_fuzz::asText(data, size), "fuzz.pgm", o));
    (void)s.evaluate(s.domainBox().center());
  });
}
