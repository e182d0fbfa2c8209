#pragma once
// Counts the heap allocations of a test program (the installed ommpc/testing header); include
// from exactly one translation unit per test program (each test program is one file). Tests
// read g_allocations before and after the code that must not allocate.
#include "ommpc/testing/count_allocations.hpp"

static std::atomic<long>& g_allocations = ommpc::testing::allocationCount;
