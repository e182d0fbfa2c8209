#pragma once
/// \file count_allocations.hpp
/// Counts the heap allocations of a test program by replacing the global operator new/delete:
/// include it from exactly one translation unit of the program, then read
/// ommpc::testing::allocationCount before and after the code that must not allocate (the
/// SystemSuite's StepDoesNotAllocate does).
#include <cstdlib>
#include <new>

#include "ommpc/testing/allocation_count.hpp"

// noinline: GCC otherwise pairs the inlined malloc/free with new/delete and warns.
[[gnu::noinline]] void* operator new(std::size_t n) {
  ++ommpc::testing::allocationCount;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t n) {
  return operator new(n);
}
[[gnu::noinline]] void* operator new(std::size_t n, std::align_val_t a) {
  ++ommpc::testing::allocationCount;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t n, std::align_val_t a) {
  return operator new(n, a);
}
[[gnu::noinline]] void operator delete(void* p) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete[](void* p) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
