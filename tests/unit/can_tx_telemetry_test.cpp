// The CAN TX ring in the segment (shm::CanTxRing) and the pipeline's TransmitTelemetry that
// writes it from the CAN sink's thread: what an observer in another process reads is what the
// sink reported (trigger sequence, times, flags, counts); the ring is separate from the
// tracker's, overwrite-oldest, and a lapped reader counts what it lost; the writer does not
// allocate.
#include <gtest/gtest.h>

#include <thread>

#include "allocation_counter.hpp"
#include "dartcatch/rt/pipeline/transmit_telemetry.hpp"
#include "dartcatch/shm/observer.hpp"
#include "dartcatch/shm/publisher.hpp"
#include "shm_test_names.hpp"

namespace dartcatch {
namespace {

shm::SegmentConfig small_config() {
  shm::SegmentConfig c;
  c.slot_count = 4;
  c.max_frame_bytes = 10000;
  c.max_readers = 2;
  c.reader_ring_capacity = 4;
  c.telemetry_capacity = 8;
  return c;
}

setpoint::TransmitStamp stamp(std::int64_t seq) {
  setpoint::TransmitStamp s;
  s.trigger_sequence = seq;
  s.trigger_ns = 1'000'000'000 + seq * 10'000'000;
  s.handed_ns = s.trigger_ns + 4'000'000;
  s.transmit_ns = s.handed_ns + 25'000 + seq;
  s.setpoint_sequence = static_cast<std::uint32_t>(seq / 2);
  s.hardware_stamp = seq % 3 == 0;
  return s;
}

TEST(CanTxTelemetry, ObserverReadsTheStampsAndCountsTheSinkReported) {
  const auto name = test::unique_shm_name();
  auto pub = shm::Publisher::create(name, small_config());
  ASSERT_TRUE(pub.has_value()) << pub.error().message;
  auto observer = shm::Observer::observe(name);
  ASSERT_TRUE(observer.has_value()) << observer.error().message;
  EXPECT_EQ(observer->can_tx_counters().active.load(), 0u);  // until a pipeline says its sink stamps

  rt::TransmitTelemetry telemetry(pub->can_tx(), pub->can_tx_counters());
  setpoint::TransmitListener& listener = telemetry;
  // As the sink calls it: on its own thread.
  std::thread sink_thread([&] {
    for (std::int64_t seq = 10; seq < 15; ++seq) listener.on_transmitted(stamp(seq));
    listener.on_counts({7, 5, 1});
  });
  sink_thread.join();

  shm::CanTxRing::Cursor cursor;
  for (std::int64_t seq = 10; seq < 15; ++seq) {
    const auto r = observer->can_tx().read(cursor);
    ASSERT_TRUE(r.has_value()) << seq;
    const setpoint::TransmitStamp want = stamp(seq);
    EXPECT_EQ(r->trigger_sequence, static_cast<std::uint64_t>(seq));
    EXPECT_EQ(r->trigger_ns, static_cast<std::uint64_t>(want.trigger_ns));
    EXPECT_EQ(r->handed_ns, static_cast<std::uint64_t>(want.handed_ns));
    EXPECT_EQ(r->tx_ns, static_cast<std::uint64_t>(want.transmit_ns));
    EXPECT_EQ(r->setpoint_sequence, want.setpoint_sequence);
    EXPECT_EQ(r->flags, want.hardware_stamp ? shm::can_tx_flag_hardware : 0u);
  }
  EXPECT_FALSE(observer->can_tx().read(cursor).has_value());
  EXPECT_EQ(observer->can_tx_counters().setpoints_sent.load(), 7u);
  EXPECT_EQ(observer->can_tx_counters().stamped.load(), 5u);
  EXPECT_EQ(observer->can_tx_counters().unmatched.load(), 1u);
  EXPECT_GT(observer->can_tx_counters().updated_ns.load(), 0u);
  // The tracker's ring is another one: untouched.
  shm::TelemetryRing::Cursor stages;
  EXPECT_FALSE(observer->telemetry().read(stages).has_value());
  EXPECT_EQ(observer->telemetry().written(), 0u);
}

TEST(CanTxTelemetry, RingOverwritesTheOldestAndALappedReaderCountsTheLoss) {
  const auto name = test::unique_shm_name();
  auto pub = shm::Publisher::create(name, small_config());
  ASSERT_TRUE(pub.has_value());
  auto observer = shm::Observer::observe(name);
  ASSERT_TRUE(observer.has_value());
  rt::TransmitTelemetry telemetry(pub->can_tx(), pub->can_tx_counters());
  EXPECT_EQ(observer->can_tx().capacity(), small_config().telemetry_capacity);  // one setpoint per trigger at most
  for (std::int64_t seq = 0; seq < 20; ++seq) telemetry.on_transmitted(stamp(seq));
  shm::CanTxRing::Cursor cursor;
  const auto oldest = observer->can_tx().read(cursor);
  ASSERT_TRUE(oldest.has_value());
  EXPECT_EQ(oldest->trigger_sequence, 12u);
  EXPECT_EQ(cursor.lost, 12u);
  std::uint64_t read = 1;
  while (observer->can_tx().read(cursor)) ++read;
  EXPECT_EQ(read, 8u);
}

TEST(CanTxTelemetry, WritingDoesNotAllocate) {
  const auto name = test::unique_shm_name();
  auto pub = shm::Publisher::create(name, small_config());
  ASSERT_TRUE(pub.has_value());
  rt::TransmitTelemetry telemetry(pub->can_tx(), pub->can_tx_counters());
  const long before = test::allocation_count();
  for (std::int64_t seq = 0; seq < 100; ++seq) {
    telemetry.on_transmitted(stamp(seq));
    telemetry.on_counts({static_cast<std::uint64_t>(seq), static_cast<std::uint64_t>(seq), 0});
  }
  EXPECT_EQ(test::allocation_count(), before);
}

}  // namespace
}  // namespace dartcatch
