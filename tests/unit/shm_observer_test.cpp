// Observer: the profiler's read-only look at a producer's segment. It takes no reader id (so
// publish() delivers exactly as before), maps the segment read-only, sees telemetry, counters and
// latest state, and says why it cannot observe (absent, other layout, retired).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <fstream>
#include <optional>
#include <string>

#include "dartcatch/shm/observer.hpp"
#include "dartcatch/shm/publisher.hpp"
#include "dartcatch/shm/subscriber.hpp"
#include "shm_test_names.hpp"

namespace dartcatch::shm {
namespace {

SegmentConfig small_config() {
  SegmentConfig c;
  c.slot_count = 4;
  c.max_frame_bytes = 10000;
  c.max_readers = 3;
  c.reader_ring_capacity = 4;
  c.telemetry_capacity = 8;
  return c;
}

StageTimestamps record(std::uint64_t seq) {
  StageTimestamps t;
  t.frame_sequence = seq;
  for (int k = 0; k < static_cast<int>(Stage::count); ++k) t.t_ns[k] = 1000 * seq + static_cast<std::uint64_t>(k);
  t.cameras_present = 3;
  t.flags = stage_flag_setpoint;
  return t;
}

TEST(ShmObserver, TakesNoReaderIdAndPublishDeliversAsWithoutIt) {
  const auto name = test::unique_shm_name();
  auto pub = Publisher::create(name, small_config());
  ASSERT_TRUE(pub.has_value()) << pub.error().message;
  auto reader = Subscriber::attach(name);
  ASSERT_TRUE(reader.has_value());
  auto observer = Observer::observe(name);
  ASSERT_TRUE(observer.has_value()) << observer.error().message;
  EXPECT_EQ(pub->active_readers(), 1u);
  EXPECT_EQ(observer->header().active_reader_mask.load(), 1u << reader->reader_id());
  auto loan = pub->loan();
  ASSERT_TRUE(loan.has_value());
  EXPECT_EQ(pub->publish(std::move(*loan)), 1u);  // only the subscriber gets it
  EXPECT_EQ(observer->counters().published.load(), 1u);
  {
    auto sample = reader->take();
    ASSERT_TRUE(sample.has_value());
  }
  EXPECT_EQ(pub->free_slots(), small_config().slot_count);  // nothing held on the observer's behalf
}

TEST(ShmObserver, MapsTheSegmentReadOnlyAndWithoutThePayloads) {
  const auto name = test::unique_shm_name();
  auto pub = Publisher::create(name, small_config());
  ASSERT_TRUE(pub.has_value());
  const std::size_t producer_bytes = pub->region().size();
  auto observer = Observer::observe(name);
  ASSERT_TRUE(observer.has_value());
  EXPECT_LT(observer->mapped_bytes(), producer_bytes);
  EXPECT_EQ(observer->mapped_bytes(), compute_layout(small_config()).payloads);
  // Two mappings of the name in this process: the producer's (rw) and the observer's (r--).
  std::ifstream maps("/proc/self/maps");
  std::string line;
  int read_only = 0, writable = 0;
  while (std::getline(maps, line)) {
    if (line.find("/dev/shm" + name) == std::string::npos) continue;
    const std::string perms = line.substr(line.find(' ') + 1, 4);
    (perms[1] == 'w' ? writable : read_only) += 1;
  }
  EXPECT_EQ(read_only, 1);
  EXPECT_EQ(writable, 1);
}

TEST(ShmObserver, ReadsTelemetryCountersAndLatestStateTheProducerWrites) {
  const auto name = test::unique_shm_name();
  auto pub = Publisher::create(name, small_config());
  ASSERT_TRUE(pub.has_value());
  auto observer = Observer::observe(name);
  ASSERT_TRUE(observer.has_value());
  TelemetryRing::Cursor cursor;
  for (std::uint64_t s = 0; s < 5; ++s) pub->telemetry().write(record(s));
  for (std::uint64_t s = 0; s < 5; ++s) {
    const auto r = observer->telemetry().read(cursor);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->frame_sequence, s);
    EXPECT_EQ(r->t_ns[5], 1000 * s + 5);
    EXPECT_EQ(r->cameras_present, 3u);
    EXPECT_EQ(r->flags, stage_flag_setpoint);
  }
  EXPECT_FALSE(observer->telemetry().read(cursor).has_value());
  // Lapped (capacity 8): the observer skips to the oldest still there and counts the rest lost.
  for (std::uint64_t s = 5; s < 25; ++s) pub->telemetry().write(record(s));
  const auto oldest = observer->telemetry().read(cursor);
  ASSERT_TRUE(oldest.has_value());
  EXPECT_EQ(oldest->frame_sequence, 17u);
  EXPECT_EQ(cursor.lost, 12u);

  pub->camera_counters().frames.store(42);
  pub->camera_counters().incomplete.store(3);
  EXPECT_EQ(observer->camera_counters().frames.load(), 42u);
  EXPECT_EQ(observer->camera_counters().incomplete.load(), 3u);
  LatestState latest;
  latest.frame_sequence = 77;
  pub->latest_state().write(latest);
  const auto seen = observer->latest_state().read();
  ASSERT_TRUE(seen.has_value());
  EXPECT_EQ(seen->frame_sequence, 77u);
  EXPECT_TRUE(observer->producer_alive());
  EXPECT_EQ(observer->producer_pid(), getpid());
}

TEST(ShmObserver, SaysWhySegmentCannotBeObserved) {
  const auto name = test::unique_shm_name();
  auto absent = Observer::observe(name);
  ASSERT_FALSE(absent.has_value());
  EXPECT_EQ(absent.error().kind, ObserveFailure::not_found);
  EXPECT_NE(absent.error().message.find(name), std::string::npos);

  auto region = Region::create(name, small_config());
  ASSERT_TRUE(region.has_value());
  region->header().layout_version = layout_version + 1;
  auto other = Observer::observe(name);
  ASSERT_FALSE(other.has_value());
  EXPECT_EQ(other.error().kind, ObserveFailure::incompatible);
  EXPECT_NE(other.error().message.find("layout_version: segment has " + std::to_string(layout_version + 1) +
                                       ", this process expects " + std::to_string(layout_version)),
            std::string::npos)
      << other.error().message;
}

// A producer sizes the segment, pre-faults it and writes the header last: a profiler that looks
// meanwhile is told "not yet" (and waits), not "another build".
TEST(ShmObserver, SegmentBeingCreatedIsNotLiveYetRatherThanIncompatible) {
  const auto name = test::unique_shm_name();
  const int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(ftruncate(fd, static_cast<off_t>(compute_layout(small_config()).total_bytes)), 0);
  close(fd);
  auto o = Observer::observe(name);
  shm_unlink(name.c_str());
  ASSERT_FALSE(o.has_value());
  EXPECT_EQ(o.error().kind, ObserveFailure::not_live) << o.error().message;
}

// The moment between the producer's shm_open and its ftruncate: an empty segment.
TEST(ShmObserver, SegmentNotSizedYetIsNotLiveYetRatherThanIncompatible) {
  const auto name = test::unique_shm_name();
  const int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
  ASSERT_GE(fd, 0);
  close(fd);
  auto o = Observer::observe(name);
  shm_unlink(name.c_str());
  ASSERT_FALSE(o.has_value());
  EXPECT_EQ(o.error().kind, ObserveFailure::not_live) << o.error().message;
  EXPECT_NE(o.error().message.find("not sized yet"), std::string::npos) << o.error().message;
}

TEST(ShmObserver, ProducerGoneIsNoticed) {
  const auto name = test::unique_shm_name();
  std::optional<Observer> observer;
  {
    auto pub = Publisher::create(name, small_config());
    ASSERT_TRUE(pub.has_value());
    auto o = Observer::observe(name);
    ASSERT_TRUE(o.has_value());
    observer.emplace(std::move(*o));
    pub->telemetry().write(record(1));
    EXPECT_TRUE(observer->producer_alive());
  }
  // Retired and unlinked, but the observer's mapping still holds what was written last.
  EXPECT_FALSE(observer->producer_alive());
  TelemetryRing::Cursor cursor;
  const auto r = observer->telemetry().read(cursor);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->frame_sequence, 1u);
  EXPECT_EQ(Observer::observe(name).error().kind, ObserveFailure::not_found);
}

}  // namespace
}  // namespace dartcatch::shm
