#pragma once
// The counters of support/allocation_counter.hpp, for the other translation units of a
// program that counts: the heap allocations while `counting` is set.

#include <atomic>

namespace allocation_counter {
inline std::atomic<long> allocations{0};
inline std::atomic<bool> counting{false};
/// Called by every allocation function.
inline void count() noexcept {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace allocation_counter
