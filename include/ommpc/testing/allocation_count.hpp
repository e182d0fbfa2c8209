#pragma once
/// \file allocation_count.hpp
/// The counter that count_allocations.hpp increments on every heap allocation of the program
/// (0 forever when that header is not included anywhere).
#include <atomic>

namespace ommpc::testing {
inline std::atomic<long> allocationCount{0};
}  // namespace ommpc::testing
