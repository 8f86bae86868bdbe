// Replaces the global operator new of the test executable to record the largest
// single allocation, so tests can assert that a header promising 10^11 vertices
// is refused before anything that size is allocated.
#include <atomic>
#include <cstdlib>
#include <new>

#include "io_test_util.h"

namespace {
std::atomic<std::size_t> g_max_allocation{0};
}

namespace bodyskin::iotest {
void reset_max_allocation() { g_max_allocation.store(0); }
std::size_t max_allocation() { return g_max_allocation.load(); }
}  // namespace bodyskin::iotest

void* operator new(std::size_t n) {
  std::size_t seen = g_max_allocation.load(std::memory_order_relaxed);
  while (n > seen && !g_max_allocation.compare_exchange_weak(seen, n, std::memory_order_relaxed)) {
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
