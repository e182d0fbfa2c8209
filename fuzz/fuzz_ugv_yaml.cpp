// The whole ground-vehicle configuration, through its public loader (a temporary file).
#include "fuzz_common.hpp"
#include "ommpc/sim/ugv_scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = ommpc_fuzz::writeTemp(data, size, ".yaml");
  return ommpc_fuzz::expectOnlyOmmpcErrors([&] { (void)ommpc::sim::UgvSimConfig::load(path); });
}
