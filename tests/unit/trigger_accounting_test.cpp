// Frames against trigger events: every released trigger is matched, counted as having no event,
// or found at the wrong time; pulses no frame came for are counted once.
#include <gtest/gtest.h>

#include "dartcatch/rt/pipeline/trigger_accounting.hpp"

namespace dartcatch::rt {
namespace {

constexpr std::int64_t kPeriod = 10'000'000;

trigger::TriggerEvent pulse(std::int64_t seq) {
  trigger::TriggerEvent e;
  e.sequence = seq;
  e.host_ns = 1'000'000 + seq * kPeriod + 3'000;  // the source's clock: 3 us after the cameras'
  e.quality = trigger::TimestampQuality::measured_edge;
  return e;
}

TEST(TriggerAccounting, MatchesCountsMissingEventsPulsesWithoutFramesAndMismatches) {
  trigger::TriggerEventLog log(64, kPeriod);
  for (std::int64_t s = 0; s < 20; ++s) {
    if (s != 7) log.record(pulse(s));  // the source lost pulse 7
  }
  TriggerAccounting accounting(&log);
  auto frames_at = [](std::int64_t seq) { return 1'000'000 + seq * kPeriod; };
  // Triggers 0..5 with frames; 6 had none (both cameras lost it); 7 has frames but no event;
  // 8 frames whose trigger time is 4 ms off the event's; 9..10 fine; 11..13 no frames; 14.
  for (std::int64_t s = 0; s <= 5; ++s) {
    const auto e = accounting.released(s, frames_at(s));
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->host_ns, frames_at(s) + 3'000) << "the event's time is the one to use";
  }
  EXPECT_FALSE(accounting.released(7, frames_at(7)).has_value());
  EXPECT_TRUE(accounting.released(8, frames_at(8) + 4'000'000).has_value());
  EXPECT_TRUE(accounting.released(9, frames_at(9)).has_value());
  EXPECT_TRUE(accounting.released(10, frames_at(10)).has_value());
  EXPECT_TRUE(accounting.released(14, frames_at(14)).has_value());
  const TriggerAccountingCounters& c = accounting.counters();
  EXPECT_EQ(c.events_matched, 10u);
  EXPECT_EQ(c.triggers_without_event, 1u);
  EXPECT_EQ(c.events_without_frames, 4u) << "6, 11, 12, 13 (7 had no event to miss)";
  EXPECT_EQ(c.time_mismatches, 1u) << "4 ms > a quarter period; 3 us is not";
}

TEST(TriggerAccounting, AnEventNotYetLoggedIsJudgedWhenTheLogMovesPastIt) {
  trigger::TriggerEventLog log(64, kPeriod);
  for (std::int64_t s = 0; s <= 3; ++s) log.record(pulse(s));
  TriggerAccounting accounting(&log);
  for (std::int64_t s = 0; s <= 3; ++s) ASSERT_TRUE(accounting.released(s, 1'000'000 + s * kPeriod));
  // 4's and 6's frames are processed before the source's reader logged them; 5 had no frames.
  EXPECT_FALSE(accounting.released(4, 1'000'000 + 4 * kPeriod).has_value());
  EXPECT_FALSE(accounting.released(6, 1'000'000 + 6 * kPeriod).has_value());
  EXPECT_EQ(accounting.unsettled(), 3u);
  EXPECT_EQ(accounting.counters().triggers_without_event, 0u) << "not judged yet";
  log.record(pulse(4));
  log.record(pulse(5));
  // 6 never comes (the source lost it); 7 shows the log is past it.
  log.record(pulse(7));
  accounting.settle();
  EXPECT_EQ(accounting.unsettled(), 0u);
  const TriggerAccountingCounters& c = accounting.counters();
  EXPECT_EQ(c.events_matched, 5u);
  EXPECT_EQ(c.events_matched_late, 1u);
  EXPECT_EQ(c.events_without_frames, 1u) << "5";
  EXPECT_EQ(c.triggers_without_event, 1u) << "6";
}

TEST(TriggerAccounting, WithoutALogNothingIsCountedOrReturned) {
  TriggerAccounting accounting(nullptr);
  EXPECT_FALSE(accounting.released(3, 100).has_value());
  EXPECT_EQ(accounting.counters().events_matched + accounting.counters().triggers_without_event, 0u);
}

}  // namespace
}  // namespace dartcatch::rt
