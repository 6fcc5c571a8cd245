// Counts heap allocations in a test binary: replaces the malloc family (which Eigen's aligned_malloc and
// libstdc++ reach) and operator new (which goes through malloc here, so each allocation counts once).
// Include it in exactly ONE source file of a test binary: it defines the replacement functions.
//   formsim_test::g_alloc_counting = true; ... ; formsim_test::g_alloc_counting = false;
//   formsim_test::g_allocs.load()   // allocations while counting was on
#pragma once
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace formsim_test {
inline std::atomic<bool> g_alloc_counting{false};
inline std::atomic<long> g_allocs{0};
inline void CountAllocation() {
  if (g_alloc_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace formsim_test

extern "C" {
void* malloc(std::size_t n) { formsim_test::CountAllocation(); return __libc_malloc(n); }
void* calloc(std::size_t a, std::size_t b) { formsim_test::CountAllocation(); return __libc_calloc(a, b); }
void* realloc(void* p, std::size_t n) { formsim_test::CountAllocation(); return __libc_realloc(p, n); }
void free(void* p) { __libc_free(p); }
void* aligned_alloc(std::size_t al, std::size_t n) { formsim_test::CountAllocation(); return __libc_memalign(al, n); }
int posix_memalign(void** out, std::size_t al, std::size_t n) {
  formsim_test::CountAllocation();
  *out = __libc_memalign(al, n);
  return *out ? 0 : ENOMEM;
}
}

void* operator new(std::size_t n) {
  if (void* p = std::malloc(n ? n : 1)) return p;  // counted by malloc
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
