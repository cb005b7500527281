// Counting replacements of the global operator new and of glibc's malloc family (see
// alloc_counter.hpp). Counters are lock-free atomics, constant-initialised, so they work for
// allocations made before main. In a sanitizer build (RNSIM_SANITIZE) nothing is replaced:
// AddressSanitizer owns malloc and operator new, and memory from glibc's __libc_malloc freed
// through it would be reported; the counters stay 0, countsMalloc() is false, and
// scripts/test-sanitize.sh leaves out the tests that count.
#include "tests/support/alloc_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {

std::atomic<unsigned long> g_operator_new{0};
std::atomic<unsigned long> g_malloc{0};

#if !defined(RNSIM_SANITIZE)
void* allocate(std::size_t n) {
  g_operator_new.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}

void* allocateAligned(std::size_t n, std::align_val_t a) {
  g_operator_new.fetch_add(1, std::memory_order_relaxed);
  void* p = nullptr;
  const std::size_t align = static_cast<std::size_t>(a) < sizeof(void*) ? sizeof(void*)
                                                                        : static_cast<std::size_t>(a);
  if (posix_memalign(&p, align, n ? n : 1) != 0) throw std::bad_alloc();
  return p;
}
#endif

}  // namespace

namespace rnsim::bench {

AllocCount allocCount() {
  AllocCount c;
  c.operator_new = g_operator_new.load(std::memory_order_relaxed);
  c.malloc = g_malloc.load(std::memory_order_relaxed);
  return c;
}

bool countsMalloc() {
#if defined(__GLIBC__) && !defined(RNSIM_SANITIZE)
  return true;
#else
  return false;
#endif
}

}  // namespace rnsim::bench

#if !defined(RNSIM_SANITIZE)
// ---- global operator new / delete ----
void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try { return allocate(n); } catch (...) { return nullptr; }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try { return allocate(n); } catch (...) { return nullptr; }
}
void* operator new(std::size_t n, std::align_val_t a) { return allocateAligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return allocateAligned(n, a); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try { return allocateAligned(n, a); } catch (...) { return nullptr; }
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try { return allocateAligned(n, a); } catch (...) { return nullptr; }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

// ---- the malloc family (glibc: a definition in the executable replaces libc's for every
// library; each forwards to glibc's own implementation, __libc_*) ----
#if defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) noexcept {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) noexcept {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) noexcept {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) noexcept {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) noexcept {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) noexcept {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  if (a % sizeof(void*) != 0 || (a & (a - 1)) != 0) return 22;  // EINVAL
  void* p = __libc_memalign(a, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* valloc(std::size_t n) noexcept {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) noexcept {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  return __libc_pvalloc(n);
}
void free(void* p) noexcept { __libc_free(p); }
}
#endif  // __GLIBC__
#endif  // !RNSIM_SANITIZE
