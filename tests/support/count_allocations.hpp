// Counting heap allocations: this header replaces the global operator new/delete of the test
// binary that includes it, and counts allocations while ars::test::counting is set. Include it
// in exactly one source file of a test binary (replacement functions may be defined once).
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace ars::test {
inline std::atomic<bool> counting{false};
inline std::atomic<long> allocations{0};
}  // namespace ars::test

void* operator new(std::size_t size) {
  if (ars::test::counting) ++ars::test::allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (ars::test::counting) ++ars::test::allocations;
  return std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t& t) noexcept {
  return operator new(size, t);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
