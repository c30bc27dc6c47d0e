#pragma once
// Counts heap allocations made through the global operator new (replaced in allocation_counter.cpp) by the
// calling thread, so that tests and `agi rt-bench` can prove a real-time step allocates nothing (STYLE.md,
// example 12). Linking the library `agi_allocation_counter` into a program replaces that program's operator new;
// the cost is one thread-local increment per allocation.
#include <cstddef>

namespace agi::rt {

/// Allocations made by this thread since the program started.
std::size_t threadAllocations();

/// Allocations by this thread within the scope's lifetime.
class AllocationScope {
 public:
  AllocationScope() : start_(threadAllocations()) {}
  std::size_t count() const { return threadAllocations() - start_; }

 private:
  std::size_t start_;
};

}  // namespace agi::rt
