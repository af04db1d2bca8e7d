#pragma once
// Counts heap allocations while `counting` is set (the controller step must make none):
// replaces the C library's allocation functions, which operator new and Eigen's dynamic
// matrices (std::malloc) both reach, so that neither goes unseen. glibc only (it gives
// the __libc_* originals); include it in exactly one translation unit of a program; not
// under the sanitizers, which replace these functions themselves.

#include <cerrno>
#include <cstddef>

#include "allocation_count.hpp"

#ifndef __GLIBC__
#error "support/allocation_counter.hpp replaces glibc's malloc family"
#endif

extern "C" {
void* __libc_malloc(std::size_t n);
void* __libc_calloc(std::size_t count, std::size_t n);
void* __libc_realloc(void* p, std::size_t n);
void* __libc_memalign(std::size_t alignment, std::size_t n);
void* __libc_valloc(std::size_t n);
void* __libc_pvalloc(std::size_t n);

void* malloc(std::size_t n) noexcept {
  allocation_counter::count();
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) noexcept {
  allocation_counter::count();
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) noexcept {
  allocation_counter::count();
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  allocation_counter::count();
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  allocation_counter::count();
  return __libc_memalign(alignment, n);
}
void* valloc(std::size_t n) noexcept {
  allocation_counter::count();
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) noexcept {
  allocation_counter::count();
  return __libc_pvalloc(n);
}
int posix_memalign(void** p, std::size_t alignment, std::size_t n) noexcept {
  allocation_counter::count();
  *p = __libc_memalign(alignment, n);
  return *p ? 0 : ENOMEM;
}
}
