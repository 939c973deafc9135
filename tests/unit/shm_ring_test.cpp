// Single-thread semantics of the SPSC ring: FIFO order, full, empty, wrap-around.
#include <gtest/gtest.h>

#include <cstdint>
#include <new>
#include <vector>

#include "dartcatch/shm/spsc_ring.hpp"

namespace dartcatch::shm {
namespace {

struct RingMemory {
  explicit RingMemory(std::uint32_t capacity)
      : bytes(SpscRing<std::uint64_t>::bytes_for(capacity)),
        memory(::operator new(bytes, std::align_val_t{cache_line})),
        ring(SpscRing<std::uint64_t>::construct_at(memory, capacity)) {}
  ~RingMemory() { ::operator delete(memory, std::align_val_t{cache_line}); }
  std::size_t bytes;
  void* memory;
  SpscRing<std::uint64_t>* ring;
};

TEST(ShmSpscRing, PopsInPushOrder) {
  RingMemory m(8);
  for (std::uint64_t i = 1; i <= 5; ++i) ASSERT_TRUE(m.ring->try_push(i * 10));
  EXPECT_EQ(m.ring->size(), 5u);
  for (std::uint64_t i = 1; i <= 5; ++i) {
    std::uint64_t v = 0;
    ASSERT_TRUE(m.ring->try_pop(v));
    EXPECT_EQ(v, i * 10);
  }
}

TEST(ShmSpscRing, EmptyPopFailsAndLeavesOutputAlone) {
  RingMemory m(4);
  std::uint64_t v = 77;
  EXPECT_FALSE(m.ring->try_pop(v));
  EXPECT_EQ(v, 77u);
}

TEST(ShmSpscRing, FullPushFailsWithoutOverwriting) {
  RingMemory m(4);
  for (std::uint64_t i = 0; i < 4; ++i) ASSERT_TRUE(m.ring->try_push(i));
  EXPECT_FALSE(m.ring->try_push(99));
  std::uint64_t v = 0;
  ASSERT_TRUE(m.ring->try_pop(v));
  EXPECT_EQ(v, 0u);
  EXPECT_TRUE(m.ring->try_push(4));
  EXPECT_FALSE(m.ring->try_push(5));
}

TEST(ShmSpscRing, WrapsAroundManyTimes) {
  RingMemory m(4);
  std::uint64_t next_out = 0;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(m.ring->try_push(i));
    if (i % 3 == 2) {  // drain in bursts so the fill level varies across wraps
      std::uint64_t v = 0;
      while (m.ring->try_pop(v)) EXPECT_EQ(v, next_out++);
    }
  }
  std::uint64_t v = 0;
  while (m.ring->try_pop(v)) EXPECT_EQ(v, next_out++);
  EXPECT_EQ(next_out, 1000u);
}

TEST(ShmSpscRing, ItemsStartCacheLineAligned) {
  EXPECT_EQ(sizeof(SpscRing<std::uint32_t>) % cache_line, 0u);
  EXPECT_TRUE(SpscRing<std::uint32_t>::valid_capacity(16));
  EXPECT_FALSE(SpscRing<std::uint32_t>::valid_capacity(12));
  EXPECT_FALSE(SpscRing<std::uint32_t>::valid_capacity(0));
}

TEST(ShmSpscRing, ResetDiscardsQueuedItems) {
  RingMemory m(4);
  m.ring->try_push(1);
  m.ring->try_push(2);
  std::vector<std::uint64_t> seen;
  m.ring->for_each_queued([&](std::uint64_t v) { seen.push_back(v); });
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{1, 2}));
  m.ring->reset_consumer_to_producer();
  std::uint64_t v = 0;
  EXPECT_FALSE(m.ring->try_pop(v));
  EXPECT_EQ(m.ring->size(), 0u);
}

}  // namespace
}  // namespace dartcatch::shm
