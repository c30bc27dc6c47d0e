#pragma once
// Tests count allocations with the project's counter (rt_tools/allocation_counter.hpp).
#include "rt_tools/allocation_counter.hpp"

namespace agi::test {
using rt::AllocationScope;
using rt::threadAllocations;
}  // namespace agi::test
