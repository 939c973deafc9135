// The replay trigger source and its timeline: a log's events come out with the log's exact
// intervals (shifted to this run), each no earlier than its time, with the log's sequences
// (gaps kept and counted), quality and uncertainty; the timeline places pulses the log has no
// event for between their neighbours and continues at the median period after the end.
#include <gtest/gtest.h>

#include <ctime>
#include <thread>

#include "dartcatch/drivers/trigger/replay_trigger_source.hpp"

namespace dartcatch::trigger {
namespace {

std::int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

std::vector<TriggerEvent> log_with_jitter_burst_and_gap() {
  // Recorded at some other time: seq from 100, host times from 7 s.
  const std::int64_t offsets_us[] = {0, 1003, 1998, 3011, 3200, 3400, 3600, 5000, 6002};  // burst at 3.0..3.6 ms
  std::vector<TriggerEvent> events;
  std::int64_t seq = 100;
  for (std::size_t i = 0; i < std::size(offsets_us); ++i) {
    TriggerEvent e;
    e.sequence = seq;
    seq += i == 6 ? 3 : 1;  // after the 7th event two events are missing (lost by the recorder)
    e.host_ns = 7'000'000'000 + 1000 * offsets_us[i];
    e.uncertainty_ns = 40;
    e.quality = TimestampQuality::measured_edge;
    e.source = TriggerSourceKind::gpio;
    events.push_back(e);
  }
  return events;
}

TEST(ReplayTimeline, ShiftsTheLogAndFillsMissingPulsesBetweenNeighbours) {
  const auto log = log_with_jitter_burst_and_gap();
  const ReplayTimeline t(log, 1'000'000'000);
  EXPECT_EQ(t.trigger_ns(0), 1'000'000'000);
  EXPECT_EQ(t.trigger_ns(1), 1'001'003'000);
  EXPECT_EQ(t.trigger_ns(4), 1'003'200'000);
  // Sequences 7 and 8 have no event: between 6 (3.6 ms) and 9 (5.0 ms), in proportion.
  EXPECT_EQ(t.trigger_ns(6), 1'003'600'000);
  EXPECT_EQ(t.trigger_ns(7), 1'003'600'000 + 1'400'000 / 3);
  EXPECT_EQ(t.trigger_ns(9), 1'005'000'000);
  EXPECT_EQ(t.trigger_ns(10), 1'006'002'000);
  EXPECT_EQ(t.last_sequence(), 10);
  EXPECT_EQ(t.trigger_ns(12), 1'006'002'000 + 2 * t.period_ns());
  for (std::int64_t s = 0; s < 14; ++s) EXPECT_LT(t.trigger_ns(s), t.trigger_ns(s + 1)) << s;
  EXPECT_EQ(t.sequence_at_or_before(1'003'300'000), 4);
}

TEST(ReplayTriggerSource, HandsOutTheLogsEventsAtTheirTimesWithGapsCounted) {
  const auto log = log_with_jitter_burst_and_gap();
  const std::int64_t first = now_ns() + 20'000'000;
  const ReplayTimeline timeline(log, first);
  ReplayTriggerSource source(timeline, "test.csv");
  EXPECT_EQ(source.name(), "replay test.csv");
  EXPECT_EQ(source.kind(), TriggerSourceKind::replay);
  TriggerSettings settings;
  ASSERT_TRUE(source.start(settings).has_value());
  TriggerSettings two_outputs;
  two_outputs.outputs[1].enabled = true;
  ReplayTriggerSource other(timeline, "x");
  EXPECT_FALSE(other.start(two_outputs).has_value());

  std::vector<TriggerEvent> got;
  const std::int64_t give_up = now_ns() + 5'000'000'000;
  while (source.status().state == TriggerState::running && now_ns() < give_up) {
    TriggerEvent e;
    if (source.poll_event(e)) {
      EXPECT_GE(now_ns(), e.host_ns);  // never before its time
      got.push_back(e);
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  ASSERT_EQ(got.size(), log.size());
  for (std::size_t i = 0; i < log.size(); ++i) {
    EXPECT_EQ(got[i].sequence, log[i].sequence - 100);
    EXPECT_EQ(got[i].host_ns - first, log[i].host_ns - log[0].host_ns);  // the log's exact intervals
    EXPECT_EQ(got[i].uncertainty_ns, 40);
    EXPECT_EQ(got[i].quality, TimestampQuality::measured_edge);
    EXPECT_EQ(got[i].source, TriggerSourceKind::replay);
  }
  EXPECT_EQ(source.status().counters.events, log.size());
  EXPECT_EQ(source.status().counters.sequence_gaps, 2u);
}

}  // namespace
}  // namespace dartcatch::trigger
