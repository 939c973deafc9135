#pragma once
// Replaces the global allocation functions so that allocations made on hot-path threads are
// counted (hot_path.hpp). Include it in exactly ONE source file of an executable — the
// `dartcatch` program's main.cpp and the pipeline tests do; never in a library.
#include <cstdlib>
#include <new>

#include "dartcatch/rt/runtime/hot_path.hpp"

namespace dartcatch::rt::hot_path::probe {

inline void* allocate(std::size_t size) noexcept {
  note_allocation();
  return std::malloc(size == 0 ? 1 : size);
}

inline void* allocate_aligned(std::size_t size, std::align_val_t align) noexcept {
  note_allocation();
  const auto a = static_cast<std::size_t>(align);
  const std::size_t rounded = (size + a - 1) / a * a;
  return std::aligned_alloc(a, rounded == 0 ? a : rounded);
}

inline void* or_throw(void* p) {
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

// Announces the probe before main() runs.
inline const bool installed = (enable_counting(), true);

}  // namespace dartcatch::rt::hot_path::probe

void* operator new(std::size_t size) { return dartcatch::rt::hot_path::probe::or_throw(dartcatch::rt::hot_path::probe::allocate(size)); }
void* operator new[](std::size_t size) { return dartcatch::rt::hot_path::probe::or_throw(dartcatch::rt::hot_path::probe::allocate(size)); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return dartcatch::rt::hot_path::probe::allocate(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return dartcatch::rt::hot_path::probe::allocate(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  return dartcatch::rt::hot_path::probe::or_throw(dartcatch::rt::hot_path::probe::allocate_aligned(size, align));
}
void* operator new[](std::size_t size, std::align_val_t align) {
  return dartcatch::rt::hot_path::probe::or_throw(dartcatch::rt::hot_path::probe::allocate_aligned(size, align));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
