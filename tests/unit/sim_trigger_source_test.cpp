// The simulated trigger source (its own clock, or the cell's) and the pump that drains a source
// into the log the cameras read: every pulse once, in order, at the clock's times.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "dartcatch/drivers/sim/sim_trigger_source.hpp"
#include "dartcatch/drivers/trigger/trigger_pump.hpp"

namespace dartcatch::sim {
namespace {

TEST(SimTriggerSource, OwnClockGivesEveryPulseOnceInOrderAndStopsAfterCount) {
  SimTriggerSource source{SceneConfig{}};
  trigger::TriggerSettings settings;
  settings.rate_hz = 2000.0;
  settings.count = 60;
  ASSERT_TRUE(source.start(settings).has_value());
  std::vector<trigger::TriggerEvent> events;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (events.size() < 60 && std::chrono::steady_clock::now() < until) {
    trigger::TriggerEvent e;
    while (source.poll_event(e)) events.push_back(e);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ASSERT_EQ(events.size(), 60u);
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].sequence, static_cast<std::int64_t>(i));
    EXPECT_EQ(events[i].quality, trigger::TimestampQuality::scheduled);
    if (i > 0) {
      EXPECT_NEAR(static_cast<double>(events[i].host_ns - events[i - 1].host_ns), 500'000.0, 125'000.0);
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  trigger::TriggerEvent extra;
  EXPECT_FALSE(source.poll_event(extra)) << "count reached";
  EXPECT_EQ(source.status().state, trigger::TriggerState::stopped);
  EXPECT_EQ(source.status().counters.events, 60u);
}

TEST(SimTriggerSource, FollowsTheCellsClockAndRefusesAnotherRateOrOutput) {
  SceneConfig scene;
  scene.fps = 1000.0;
  const std::int64_t epoch = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::steady_clock::now().time_since_epoch()).count();
  const TriggerClock clock(scene, epoch);
  SimTriggerSource source(clock);
  trigger::TriggerSettings other;
  other.rate_hz = 500.0;
  auto refused = source.start(other);
  ASSERT_FALSE(refused.has_value());
  EXPECT_NE(refused.error().message.find("differs from the cell's trigger clock"), std::string::npos);
  trigger::TriggerSettings two = other;
  two.rate_hz = 1000.0;
  two.outputs[1] = {true, 0, 0};
  refused = source.start(two);
  ASSERT_FALSE(refused.has_value());
  EXPECT_NE(refused.error().message.find("output 1"), std::string::npos);

  trigger::TriggerSettings same;
  same.rate_hz = 1000.0;
  ASSERT_TRUE(source.start(same).has_value());
  trigger::TriggerEventLog log(256, clock.period_ns());
  trigger::TriggerPump pump(source, log);
  pump.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  pump.stop();
  source.stop();
  ASSERT_GE(log.recorded(), 20u);
  EXPECT_EQ(log.refused(), 0u);
  const std::int64_t last = log.last_sequence();
  for (std::int64_t s = last - static_cast<std::int64_t>(log.recorded()) + 1; s <= last; ++s) {
    const auto e = log.find(s);
    ASSERT_TRUE(e.has_value()) << s;
    EXPECT_EQ(e->host_ns, clock.trigger_ns(s)) << "the cameras expose on these very times";
  }
  EXPECT_EQ(pump.drained(), log.recorded());
}

}  // namespace
}  // namespace dartcatch::sim
