// Replaces the global allocation functions to count heap allocations (the "sample() must not allocate" checks).
#include <atomic>
#include <cstdlib>
#include <new>

#include "tests/references/test_support.hpp"

namespace {
std::atomic<std::size_t> g_allocations{0};

void* allocate(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

namespace agi::test {
std::size_t allocationCount() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace agi::test

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
