// Two-thread and multi-reader stress: every item arrives exactly once and in order, per ring.
// Together the tests move kSpscItems + kFanoutFrames * kFanoutReaders = 10 M items.
#include <gtest/gtest.h>

#include <atomic>
#include <new>
#include <thread>
#include <vector>

#include "dartcatch/shm/publisher.hpp"
#include "dartcatch/shm/subscriber.hpp"
#include "shm_test_names.hpp"

namespace dartcatch::shm {
namespace {

constexpr std::uint64_t kSpscItems = 4'000'000;
constexpr std::uint64_t kFanoutFrames = 2'000'000;
constexpr std::uint32_t kFanoutReaders = 3;
constexpr std::uint64_t kSeqlockWrites = 200'000;

TEST(ShmStress, SpscRingTwoThreadsNoLossNoDuplicateInOrder) {
  constexpr std::uint32_t capacity = 1024;
  void* memory = ::operator new(SpscRing<std::uint64_t>::bytes_for(capacity), std::align_val_t{cache_line});
  auto* ring = SpscRing<std::uint64_t>::construct_at(memory, capacity);
  std::uint64_t mismatches = 0, received = 0;
  std::thread consumer([&] {
    std::uint64_t expected = 0, v = 0;
    while (expected < kSpscItems) {
      if (!ring->try_pop(v)) continue;
      if (v != expected) ++mismatches;
      expected = v + 1;
      ++received;
    }
  });
  for (std::uint64_t i = 0; i < kSpscItems; ++i)
    while (!ring->try_push(i)) {
    }
  consumer.join();
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(received, kSpscItems);
  EXPECT_EQ(ring->size(), 0u);
  ::operator delete(memory, std::align_val_t{cache_line});
}

TEST(ShmStress, FanoutEveryReaderGetsEveryFrameOnceInOrder) {
  const auto name = test::unique_shm_name();
  SegmentConfig c;
  c.slot_count = 16;
  c.reader_ring_capacity = 16;  // >= slot_count: a reader ring can never be full
  c.max_frame_bytes = 64;
  c.max_readers = kFanoutReaders;
  auto publisher = Publisher::create(name, c);
  ASSERT_TRUE(publisher.has_value()) << publisher.error().message;
  std::vector<Subscriber> subscribers;
  for (std::uint32_t r = 0; r < kFanoutReaders; ++r) {
    auto s = Subscriber::attach(name);
    ASSERT_TRUE(s.has_value());
    subscribers.push_back(std::move(*s));
  }
  std::vector<std::uint64_t> mismatches(kFanoutReaders, 0), received(kFanoutReaders, 0);
  std::vector<std::thread> readers;
  for (std::uint32_t r = 0; r < kFanoutReaders; ++r)
    readers.emplace_back([&, r] {
      std::uint64_t expected = 0;
      while (expected < kFanoutFrames) {
        auto sample = subscribers[r].take();
        if (!sample) {  // more spinning threads than cores here: let the others run
          std::this_thread::yield();
          continue;
        }
        const std::uint64_t seq = sample->header().trigger_sequence;
        const auto* payload = sample->payload_as<std::uint64_t>();
        if (seq != expected || *payload != ~seq) ++mismatches[r];
        expected = seq + 1;
        ++received[r];
      }
    });
  for (std::uint64_t i = 0; i < kFanoutFrames; ++i) {
    for (;;) {  // the test, not the transport, chooses to retry: it wants no loss
      auto loan = publisher->loan();
      if (!loan) {
        std::this_thread::yield();
        continue;
      }
      loan->header().trigger_sequence = i;
      *loan->payload_as<std::uint64_t>() = ~i;
      publisher->publish(std::move(*loan));
      break;
    }
  }
  for (auto& t : readers) t.join();
  for (std::uint32_t r = 0; r < kFanoutReaders; ++r) {
    EXPECT_EQ(mismatches[r], 0u) << "reader " << r;
    EXPECT_EQ(received[r], kFanoutFrames) << "reader " << r;
  }
  EXPECT_EQ(publisher->counters().ring_full_drops.load(), 0u);
  EXPECT_EQ(publisher->counters().published.load(), kFanoutFrames);
  EXPECT_EQ(publisher->free_slots(), c.slot_count);  // every slot came back exactly once
}

TEST(ShmStress, SeqlockReaderNeverSeesATornRecord) {
  SeqlockBlock<LatestState> block;
  std::atomic<bool> done{false};
  std::uint64_t torn = 0, reads = 0;
  std::thread reader([&] {
    std::uint64_t last = 0;
    while (!done.load(std::memory_order_acquire)) {
      const auto s = block.try_read();
      if (!s) continue;
      ++reads;
      const std::uint64_t n = s->frame_sequence;
      if (s->frames_processed != n * 3 || s->tracks[7].id != static_cast<std::uint32_t>(n) || n < last) ++torn;
      last = n;
    }
  });
  LatestState s;
  for (std::uint64_t n = 1; n <= kSeqlockWrites; ++n) {
    s.frame_sequence = n;
    s.frames_processed = n * 3;
    s.tracks[7].id = static_cast<std::uint32_t>(n);
    block.write(s);
  }
  done.store(true, std::memory_order_release);
  reader.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(block.read()->frame_sequence, kSeqlockWrites);
}

TEST(ShmStress, TelemetryReaderSeesConsistentIncreasingEntries) {
  constexpr std::uint32_t capacity = 64;
  void* memory = ::operator new(TelemetryRing::bytes_for(capacity), std::align_val_t{64});
  auto* ring = TelemetryRing::construct_at(memory, capacity);
  std::atomic<bool> done{false};
  std::uint64_t bad = 0, seen = 0;
  TelemetryRing::Cursor cursor;
  std::thread reader([&] {
    std::uint64_t last = 0;
    bool first = true;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      while (auto t = ring->read(cursor)) {
        if (t->t_ns[5] != t->frame_sequence * 7 || (!first && t->frame_sequence <= last)) ++bad;
        last = t->frame_sequence;
        first = false;
        ++seen;
      }
      if (finished) break;
    }
  });
  StageTimestamps t;
  for (std::uint64_t n = 0; n < kSeqlockWrites; ++n) {
    t.frame_sequence = n;
    t.t_ns[5] = n * 7;
    ring->write(t);
  }
  done.store(true, std::memory_order_release);
  reader.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(seen + cursor.lost, kSeqlockWrites);  // every entry was either read or counted lost
  ::operator delete(memory, std::align_val_t{64});
}

}  // namespace
}  // namespace dartcatch::shm
