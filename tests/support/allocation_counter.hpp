#pragma once
// Counts every heap allocation of the test executable that includes this header (include it in
// exactly one file per executable: it replaces the global allocation functions). Hot-path tests
// read allocation_count() before and after the code under test.
#include <atomic>
#include <cstdlib>
#include <new>

namespace dartcatch::test {

inline std::atomic<long> g_allocation_count{0};

inline long allocation_count() { return g_allocation_count.load(std::memory_order_relaxed); }

inline void* counted_malloc(std::size_t size) noexcept {
  g_allocation_count.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}

inline void* counted_aligned_malloc(std::size_t size, std::align_val_t align) noexcept {
  g_allocation_count.fetch_add(1, std::memory_order_relaxed);
  const auto a = static_cast<std::size_t>(align);
  const std::size_t rounded = (size + a - 1) / a * a;
  return std::aligned_alloc(a, rounded == 0 ? a : rounded);
}

inline void* counted_or_throw(void* p) {
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

}  // namespace dartcatch::test

void* operator new(std::size_t size) { return dartcatch::test::counted_or_throw(dartcatch::test::counted_malloc(size)); }
void* operator new[](std::size_t size) { return dartcatch::test::counted_or_throw(dartcatch::test::counted_malloc(size)); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return dartcatch::test::counted_malloc(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return dartcatch::test::counted_malloc(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  return dartcatch::test::counted_or_throw(dartcatch::test::counted_aligned_malloc(size, align));
}
void* operator new[](std::size_t size, std::align_val_t align) {
  return dartcatch::test::counted_or_throw(dartcatch::test::counted_aligned_malloc(size, align));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
