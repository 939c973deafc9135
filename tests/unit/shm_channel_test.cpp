// Single-thread semantics of the frame channel: loan/publish/take/release, RAII return,
// exactly-once return, fan-out, overflow policy, zero copy, and no allocation on the hot path.
#include <gtest/gtest.h>

#include <cstring>

#include "allocation_counter.hpp"
#include "dartcatch/shm/publisher.hpp"
#include "dartcatch/shm/subscriber.hpp"
#include "shm_test_names.hpp"

namespace dartcatch::shm {
namespace {

SegmentConfig config(std::uint32_t slots, std::uint32_t ring) {
  SegmentConfig c;
  c.slot_count = slots;
  c.max_frame_bytes = 4096;
  c.max_readers = 4;
  c.reader_ring_capacity = ring;
  c.telemetry_capacity = 8;
  return c;
}

struct Pixels {
  std::uint16_t width, height;
  std::uint8_t data[1000];
};

class ShmChannel : public ::testing::Test {
 protected:
  void SetUp() override {
    name = test::unique_shm_name();
    auto p = Publisher::create(name, config(4, 4));
    ASSERT_TRUE(p.has_value()) << p.error().message;
    publisher.emplace(std::move(*p));
  }
  Subscriber subscribe() {
    auto s = Subscriber::attach(name);
    EXPECT_TRUE(s.has_value()) << (s ? "" : s.error().message);
    return std::move(*s);
  }
  void publish_sequence(std::uint64_t seq) {
    auto loan = publisher->loan();
    ASSERT_TRUE(loan.has_value());
    loan->header().trigger_sequence = seq;
    publisher->publish(std::move(*loan));
  }
  std::string name;
  std::optional<Publisher> publisher;
};

TEST_F(ShmChannel, PublishedFrameReachesTheReaderInPlace) {
  Subscriber reader = subscribe();
  auto loan = publisher->loan();
  ASSERT_TRUE(loan.has_value());
  loan->header().trigger_sequence = 12;
  loan->header().camera = 1;
  Pixels* px = loan->payload_as<Pixels>();
  ASSERT_NE(px, nullptr);
  px->width = 640;
  px->data[999] = 0xAB;
  const std::uint64_t written_at = publisher->region().offset_of(px);
  EXPECT_EQ(publisher->publish(std::move(*loan)), 1u);

  auto sample = reader.take();
  ASSERT_TRUE(sample.has_value());
  EXPECT_EQ(sample->header().trigger_sequence, 12u);
  EXPECT_EQ(sample->header().camera, 1);
  const Pixels* seen = sample->payload_as<Pixels>();
  EXPECT_EQ(seen->width, 640);
  EXPECT_EQ(seen->data[999], 0xAB);
  EXPECT_EQ(sample->payload_offset(), written_at);  // same bytes, not a copy
  EXPECT_EQ(reader.take().error(), ShmError::ring_empty);
}

TEST_F(ShmChannel, UnpublishedLoanGoesBackToThePool) {
  EXPECT_EQ(publisher->free_slots(), 4u);
  {
    auto a = publisher->loan();
    auto b = publisher->loan();
    ASSERT_TRUE(a && b);
    EXPECT_NE(a->slot(), b->slot());
    EXPECT_EQ(publisher->free_slots(), 2u);
  }
  EXPECT_EQ(publisher->free_slots(), 4u);
}

TEST_F(ShmChannel, MovedLoanReturnsOnlyOnce) {
  {
    auto a = publisher->loan();
    ASSERT_TRUE(a.has_value());
    Loan moved = std::move(*a);
    Loan again = std::move(moved);
    EXPECT_EQ(publisher->free_slots(), 3u);
  }
  EXPECT_EQ(publisher->free_slots(), 4u);
}

// A detached loan keeps its slot out of the pool with no handle; reattach() makes it a Loan
// again exactly once, and refuses slots that are free, published, or out of range.
TEST_F(ShmChannel, ADetachedLoanStaysOutOfThePoolUntilReattachedOnce) {
  Subscriber reader = subscribe();
  auto a = publisher->loan();
  ASSERT_TRUE(a.has_value());
  {
    auto handle = std::move(a);  // the handle, detached, returns nothing when it goes
    const std::uint32_t detached = std::move(*handle).detach();
    a = publisher->reattach(detached);  // reattached at once ...
    ASSERT_TRUE(a.has_value());
  }
  const std::uint32_t slot = std::move(*a).detach();  // ... and detached again
  EXPECT_EQ(publisher->free_slots(), 3u);
  auto again = publisher->reattach(slot);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->slot(), slot);
  again->header().trigger_sequence = 7;
  publisher->publish(std::move(*again));
  EXPECT_EQ(publisher->reattach(slot).error(), ShmError::not_detached) << "published: held by the reader";
  auto sample = reader.take();
  ASSERT_TRUE(sample.has_value());
  EXPECT_EQ(sample->header().trigger_sequence, 7u);
  EXPECT_TRUE(sample->release().has_value());
  EXPECT_EQ(publisher->free_slots(), 4u);
  EXPECT_EQ(publisher->reattach(slot).error(), ShmError::not_detached) << "free";
  EXPECT_EQ(publisher->reattach(4).error(), ShmError::not_detached) << "no such slot";
  {
    auto b = publisher->loan();
    ASSERT_TRUE(b.has_value());
    const std::uint32_t s = std::move(*b).detach();
    EXPECT_TRUE(publisher->reattach(s).has_value());  // dropped at once: back to the pool
  }
  EXPECT_EQ(publisher->free_slots(), 4u);
}

TEST_F(ShmChannel, PublishWithoutReadersFreesTheSlot) {
  publish_sequence(1);
  EXPECT_EQ(publisher->free_slots(), 4u);
  EXPECT_EQ(publisher->counters().published.load(), 1u);
}

TEST_F(ShmChannel, SlotReturnsWhenTheLastOfSeveralReadersReleases) {
  Subscriber a = subscribe(), b = subscribe(), c = subscribe();
  EXPECT_EQ(publisher->active_readers(), 3u);
  publish_sequence(5);
  EXPECT_EQ(publisher->free_slots(), 3u);
  auto sa = a.take();
  auto sb = b.take();
  auto sc = c.take();
  ASSERT_TRUE(sa && sb && sc);
  EXPECT_EQ(sa->slot(), sc->slot());
  EXPECT_TRUE(sa->release().has_value());
  EXPECT_TRUE(sb->release().has_value());
  EXPECT_EQ(publisher->free_slots(), 3u);  // c still holds it
  EXPECT_TRUE(sc->release().has_value());
  EXPECT_EQ(publisher->free_slots(), 4u);
  EXPECT_TRUE(sc->release().has_value());  // idempotent: nothing returned twice
  EXPECT_EQ(publisher->free_slots(), 4u);
}

TEST_F(ShmChannel, EveryReaderSeesEveryFrameInOrder) {
  Subscriber a = subscribe(), b = subscribe();
  for (std::uint64_t s = 0; s < 3; ++s) publish_sequence(s);
  for (Subscriber* r : {&a, &b})
    for (std::uint64_t s = 0; s < 3; ++s) {
      auto sample = r->take();
      ASSERT_TRUE(sample.has_value());
      EXPECT_EQ(sample->header().trigger_sequence, s);
    }
  EXPECT_EQ(publisher->free_slots(), 4u);
}

TEST_F(ShmChannel, PoolExhaustionDropsAndCountsWithoutBlocking) {
  Subscriber slow = subscribe();
  for (std::uint64_t s = 0; s < 4; ++s) publish_sequence(s);  // the reader holds all 4 slots
  auto loan = publisher->loan();
  ASSERT_FALSE(loan.has_value());
  EXPECT_EQ(loan.error(), ShmError::pool_exhausted);
  EXPECT_FALSE(publisher->loan().has_value());
  EXPECT_EQ(slow.counters().pool_exhausted_drops.load(), 2u);  // visible from the reader's mapping
  { auto first = slow.take(); ASSERT_TRUE(first.has_value()); EXPECT_EQ(first->header().trigger_sequence, 0u); }
  EXPECT_TRUE(publisher->loan().has_value());
}

TEST(ShmChannelRing, FullReaderRingDropsForThatReaderOnly) {
  const auto name = test::unique_shm_name();
  auto publisher = Publisher::create(name, config(8, 2));
  ASSERT_TRUE(publisher.has_value());
  auto slow = Subscriber::attach(name);
  auto fast = Subscriber::attach(name);
  ASSERT_TRUE(slow && fast);
  for (std::uint64_t s = 0; s < 3; ++s) {
    auto loan = publisher->loan();
    ASSERT_TRUE(loan.has_value());
    loan->header().trigger_sequence = s;
    const std::uint32_t delivered = publisher->publish(std::move(*loan));
    EXPECT_EQ(delivered, s < 2 ? 2u : 1u);
    auto got = fast->take();  // fast keeps up
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->header().trigger_sequence, s);
  }
  EXPECT_EQ(slow->ring_full_drops(), 1u);
  EXPECT_EQ(fast->ring_full_drops(), 0u);
  EXPECT_EQ(publisher->counters().ring_full_drops.load(), 1u);
  EXPECT_EQ(publisher->free_slots(), 6u);  // slow holds 0 and 1; frame 2 went back
}

TEST_F(ShmChannel, LeavingReaderIsReclaimedAndItsSlotsReturn) {
  {
    Subscriber r = subscribe();
    publish_sequence(1);
    publish_sequence(2);
    EXPECT_EQ(publisher->free_slots(), 2u);
  }
  EXPECT_EQ(publisher->free_slots(), 4u);  // the leaving reader released its queue
  EXPECT_EQ(publisher->reclaim_readers(), 1u);
  EXPECT_EQ(publisher->active_readers(), 0u);
  Subscriber next = subscribe();
  EXPECT_EQ(next.reader_id(), 0u);  // the id is free again
}

TEST_F(ShmChannel, ReaderIdsRunOut) {
  Subscriber a = subscribe(), b = subscribe(), c = subscribe(), d = subscribe();
  auto e = Subscriber::attach(name);
  ASSERT_FALSE(e.has_value());
  EXPECT_NE(e.error().message.find("reader ids"), std::string::npos);
}

TEST_F(ShmChannel, ProducerRestartIsSeenAsRetired) {
  Subscriber r = subscribe();
  publish_sequence(1);
  const std::uint64_t old_id = r.creation_id();
  auto restarted = Publisher::create(name, config(4, 4));
  ASSERT_TRUE(restarted.has_value());
  EXPECT_EQ(r.take().error(), ShmError::segment_retired);
  Subscriber again = subscribe();
  EXPECT_NE(again.creation_id(), old_id);
  auto loan = restarted->loan();
  ASSERT_TRUE(loan.has_value());
  restarted->publish(std::move(*loan));
  EXPECT_TRUE(again.take().has_value());
}

TEST_F(ShmChannel, LatestStateAndTelemetryAreSharedThroughTheSegment) {
  Subscriber r = subscribe();
  LatestState s;
  s.frame_sequence = 99;
  s.last_setpoint.valid = 1;
  publisher->latest_state().write(s);
  const auto seen = r.latest_state().read();
  ASSERT_TRUE(seen.has_value());
  EXPECT_EQ(seen->frame_sequence, 99u);
  StageTimestamps t;
  t.frame_sequence = 3;
  t.t_ns[static_cast<int>(Stage::tracker_done)] = 1234;
  publisher->telemetry().write(t);
  TelemetryRing::Cursor cursor;
  const auto got = r.telemetry().read(cursor);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->t_ns[static_cast<int>(Stage::tracker_done)], 1234u);
}

TEST_F(ShmChannel, HotPathDoesNotAllocate) {
  Subscriber r = subscribe();
  const long before = test::allocation_count();
  for (std::uint64_t s = 0; s < 100; ++s) {
    auto loan = publisher->loan();
    ASSERT_TRUE(loan.has_value());
    loan->header().trigger_sequence = s;
    publisher->publish(std::move(*loan));
    auto sample = r.take();
    ASSERT_TRUE(sample.has_value());
    EXPECT_EQ(sample->header().trigger_sequence, s);
  }
  EXPECT_EQ(test::allocation_count(), before);
}

}  // namespace
}  // namespace dartcatch::shm
