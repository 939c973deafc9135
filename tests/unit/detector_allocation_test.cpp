// detect() is hot path: after construction it must not touch the heap. Every global operator
// new of this executable is counted.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "dartcatch/rt/detector/reference_detector.hpp"
#include "detector_scene.hpp"

namespace {

std::atomic<long> g_allocations{0};

void* counted_alloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

void* counted_aligned_alloc(std::size_t size, std::align_val_t align) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const auto a = static_cast<std::size_t>(align);
  const std::size_t rounded = (size + a - 1) / a * a;
  if (void* p = std::aligned_alloc(a, rounded == 0 ? a : rounded)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t size) { return counted_alloc(size); }
void* operator new[](std::size_t size) { return counted_alloc(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size, std::align_val_t align) { return counted_aligned_alloc(size, align); }
void* operator new[](std::size_t size, std::align_val_t align) {
  return counted_aligned_alloc(size, align);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace dartcatch::rt {
namespace {

TEST(DetectorAllocation, DetectDoesNotAllocate) {
  // Several candidates, noise, and windows of different sizes, so every stage has work.
  test::RgbImage img(200, 150);
  test::paint_grey_texture(img, 8, 4);
  for (int k = 0; k < 6; ++k) img.fill_disc(20 + 32 * k, 40 + 13 * k, 6.0 + k, test::kDartBlue);
  test::add_noise(img, 12, 8);
  const BayerImage frame = test::mosaic(img);
  const BayerView windows[] = {frame.view(), test::window(frame, 40, 30, 101, 77),
                               test::window(frame, 3, 1, 1, 60), test::window(frame, 0, 0, 200, 150)};

  ReferenceDetector detector({}, 200, 150);
  for (const BayerView& w : windows) detector.detect(w);  // warm-up

  // The counter works at all: a vector here must be seen.
  const long before_probe = g_allocations.load();
  { std::vector<int> probe(10); EXPECT_EQ(probe.size(), 10u); }
  EXPECT_GT(g_allocations.load(), before_probe);

  std::size_t found = 0;
  const long before = g_allocations.load();
  for (int k = 0; k < 100; ++k) found += detector.detect(windows[k % 4]).size();
  const long during = g_allocations.load() - before;
  EXPECT_EQ(during, 0);
  EXPECT_GT(found, 100u);  // the calls did real work
}

}  // namespace
}  // namespace dartcatch::rt
