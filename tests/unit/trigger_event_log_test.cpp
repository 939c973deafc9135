// TriggerEventLog: the camera drivers' trigger timeline made of a source's real events. Held
// events are exact; lost and future pulses are inter/extrapolated so the timeline stays
// strictly increasing; out-of-order events are refused and counted; readers on other threads
// never see a torn entry.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "dartcatch/drivers/trigger/trigger_event_log.hpp"

namespace dartcatch::trigger {
namespace {

TriggerEvent event(std::int64_t seq, std::int64_t host_ns) {
  TriggerEvent e;
  e.sequence = seq;
  e.host_ns = host_ns;
  e.uncertainty_ns = seq % 7;
  e.device_ns = 3 * seq;
  e.source = TriggerSourceKind::gpio;
  e.quality = TimestampQuality::measured_edge;
  return e;
}

TEST(TriggerEventLog, HeldEventsAreExactAndCompleteUntilOverwritten) {
  TriggerEventLog log(8, 10'000'000);
  for (std::int64_t s = 0; s < 20; ++s) ASSERT_TRUE(log.record(event(s, 1'000'000'000 + s * 10'000'000 + (s % 3) * 1000)));
  for (std::int64_t s = 12; s < 20; ++s) {
    const auto e = log.find(s);
    ASSERT_TRUE(e.has_value()) << s;
    EXPECT_EQ(e->host_ns, 1'000'000'000 + s * 10'000'000 + (s % 3) * 1000);
    EXPECT_EQ(e->uncertainty_ns, s % 7);
    EXPECT_EQ(e->device_ns, 3 * s);
    EXPECT_EQ(e->quality, TimestampQuality::measured_edge);
    EXPECT_EQ(log.trigger_ns(s), e->host_ns);
  }
  EXPECT_FALSE(log.find(11).has_value()) << "overwritten by 19";
  EXPECT_FALSE(log.find(20).has_value()) << "not yet seen";
  EXPECT_EQ(log.recorded(), 20u);
  EXPECT_EQ(log.last_sequence(), 19);
}

TEST(TriggerEventLog, OutOfOrderOrRepeatedEventsAreRefusedAndCounted) {
  TriggerEventLog log(16, 1'000'000);
  ASSERT_TRUE(log.record(event(5, 100)));
  EXPECT_FALSE(log.record(event(5, 200)));   // repeated sequence
  EXPECT_FALSE(log.record(event(4, 300)));   // older sequence
  EXPECT_FALSE(log.record(event(6, 100)));   // time not after the last
  EXPECT_FALSE(log.record(event(-1, 400)));  // no sequence
  EXPECT_EQ(log.refused(), 4u);
  EXPECT_EQ(log.find(5)->host_ns, 100);
}

TEST(TriggerEventLog, PeriodIsMeasuredAndUnseenPulsesKeepTheTimelineIncreasing) {
  TriggerEventLog log(64, 5'000'000);
  EXPECT_EQ(log.period_ns(), 5'000'000) << "nominal until two events";
  // 100 Hz with a lost pulse at 4 and a late one at 6.
  for (std::int64_t s : {0, 1, 2, 3, 5, 6, 7}) log.record(event(s, s * 10'000'000 + (s == 6 ? 2'000'000 : 0)));
  EXPECT_EQ(log.period_ns(), 10'000'000);
  EXPECT_EQ(log.trigger_ns(4), 40'000'000) << "interpolated between 3 and 5";
  EXPECT_EQ(log.trigger_ns(9), 90'000'000) << "extrapolated from the last";
  std::int64_t previous = log.trigger_ns(-3);
  for (std::int64_t s = -2; s < 30; ++s) {
    const std::int64_t t = log.trigger_ns(s);
    EXPECT_GT(t, previous) << s;
    previous = t;
  }
  EXPECT_EQ(log.sequence_at_or_before(41'000'000), 4);
  EXPECT_EQ(log.sequence_at_or_before(61'999'999), 5);
  EXPECT_EQ(log.sequence_at_or_before(62'000'000), 6);
}

TEST(TriggerEventLog, ReadersOnOtherThreadsNeverSeeATornOrDecreasingTimeline) {
  TriggerEventLog log(32, 1'000);
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> bad{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < 2; ++r) {
    readers.emplace_back([&] {
      while (!done.load()) {
        const std::int64_t last = log.last_sequence();
        if (last < 2) continue;
        for (std::int64_t s = std::max<std::int64_t>(last - 40, 0); s <= last + 2; ++s) {
          if (const auto e = log.find(s); e && (e->host_ns != 7 + 1'000 * s || e->device_ns != 3 * s)) bad.fetch_add(1);
          if (log.trigger_ns(s + 1) <= log.trigger_ns(s) && log.last_sequence() == last) bad.fetch_add(1);
        }
      }
    });
  }
  for (std::int64_t s = 0; s < 200'000; ++s) log.record(event(s, 7 + 1'000 * s));
  done.store(true);
  for (auto& t : readers) t.join();
  EXPECT_EQ(bad.load(), 0u);
  EXPECT_EQ(log.refused(), 0u);
}

TEST(TriggerSettings, ValidateNamesWhatIsWrong) {
  TriggerSettings s;
  EXPECT_TRUE(validate(s).has_value());
  auto error = [](TriggerSettings t) { auto r = validate(t); return r ? std::string() : r.error().message; };
  TriggerSettings bad_rate = s;
  bad_rate.rate_hz = 0;
  EXPECT_NE(error(bad_rate).find("rate"), std::string::npos);
  TriggerSettings wide = s;
  wide.pulse_width_ns = 20'000'000;  // 100 Hz: period 10 ms
  EXPECT_NE(error(wide).find("pulse width"), std::string::npos);
  TriggerSettings none = s;
  none.outputs[0].enabled = false;
  EXPECT_NE(error(none).find("no output"), std::string::npos);
  TriggerSettings late = s;
  late.outputs[2] = {true, 9'950'000, 0};
  EXPECT_NE(error(late).find("output 2"), std::string::npos);
}

}  // namespace
}  // namespace dartcatch::trigger
