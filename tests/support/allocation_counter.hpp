#pragma once
// Replaces the global operator new/delete to count heap allocations while `counting` is
// set (the controller step must make none). Include it in exactly one translation unit
// of a program; not under the sanitizers, which replace these operators themselves.

#include <cstdlib>
#include <new>

#include "allocation_count.hpp"

void* operator new(std::size_t n) {
  if (allocation_counter::counting) ++allocation_counter::allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// GCC sees free() of a pointer that came from operator new and warns, although the
// replaced operator new above obtained it from malloc.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
