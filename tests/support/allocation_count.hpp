#pragma once
// The counters of support/allocation_counter.hpp, for the other translation units of a
// program that counts: the heap allocations while `counting` is set.

#include <atomic>

namespace allocation_counter {
inline std::atomic<long> allocations{0};
inline std::atomic<bool> counting{false};
}  // namespace allocation_counter
