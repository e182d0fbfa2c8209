// PLY point cloud (surfaces::parsePly), then the ground fit on a small grid (max_cells bounds
// the work per input; the loader's own limits are the defaults).
#include "fuzz_common.hpp"
#include "ommpc/surfaces/point_cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ommpc_fuzz::expectOnlyOmmpcErrors([&] {
    const ommpc::surfaces::PointCloud c =
        ommpc::surfaces::parsePly(ommpc_fuzz::asText(data, size), "fuzz.ply");
    ommpc::surfaces::GroundFitParams p;
    p.max_cells = 4096;
    (void)ommpc::surfaces::fitGroundSurface(c, p);
  });
}
