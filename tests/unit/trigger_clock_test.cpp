// The simulated trigger line: period, jitter, monotonicity and agreement with recordings.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "dartcatch/drivers/sim/cell.hpp"
#include "dartcatch/drivers/sim/trigger_clock.hpp"

namespace dartcatch::sim {
namespace {

SceneConfig scene_at(double fps, double jitter_ns, std::uint64_t seed = 7) {
  SceneConfig s;
  s.fps = fps;
  s.trigger_jitter_ns = jitter_ns;
  s.seed = seed;
  return s;
}

TEST(TriggerClock, PeriodIsTheRoundedInverseRate) {
  EXPECT_EQ(TriggerClock(scene_at(200.0, 0.0), 0).period_ns(), 5'000'000);
  EXPECT_EQ(TriggerClock(scene_at(30.0, 0.0), 0).period_ns(), 33'333'333);
  EXPECT_EQ(TriggerClock(scene_at(3.0, 0.0), 0).period_ns(), 333'333'333);
  EXPECT_EQ(TriggerClock(scene_at(1.5e9, 0.0), 0).period_ns(), 1);  // never 0
}

TEST(TriggerClock, WithoutJitterTriggersSitOnTheGrid) {
  const TriggerClock clock(scene_at(100.0, 0.0), 5'000'000'000, 123'456);
  for (std::int64_t k : {0, 1, 2, 99, 12345})
    EXPECT_EQ(clock.trigger_ns(k), 5'000'000'000 + 123'456 + k * 10'000'000) << k;
  EXPECT_EQ(clock.epoch_ns(), 5'000'000'000);
  EXPECT_EQ(clock.scene_ns(5'000'000'777), 777);
  EXPECT_EQ(clock.host_ns(777), 5'000'000'777);
}

TEST(TriggerClock, JitterHasTheConfiguredSigmaAndIsDeterministicBySeed) {
  const TriggerClock a(scene_at(100.0, 20'000.0, 7), 0), b(scene_at(100.0, 20'000.0, 7), 0);
  const TriggerClock other(scene_at(100.0, 20'000.0, 8), 0);
  constexpr int kCount = 20'000;
  double sum = 0.0, sum_sq = 0.0;
  int differs = 0;
  for (int k = 0; k < kCount; ++k) {
    const std::int64_t t = a.trigger_ns(k);
    EXPECT_EQ(t, b.trigger_ns(k));
    if (t != other.trigger_ns(k)) ++differs;
    const auto jitter = static_cast<double>(t - k * a.period_ns());
    sum += jitter;
    sum_sq += jitter * jitter;
  }
  const double mean = sum / kCount, sigma = std::sqrt(sum_sq / kCount - mean * mean);
  EXPECT_NEAR(mean, 0.0, 1'000.0);
  EXPECT_NEAR(sigma, 20'000.0, 1'000.0);
  EXPECT_GT(differs, kCount * 9 / 10);
}

TEST(TriggerClock, HugeJitterIsClampedSoTriggersStrictlyIncrease) {
  const TriggerClock clock(scene_at(1000.0, 5e6, 3), 0);  // sigma 5x the period
  const std::int64_t period = clock.period_ns();
  int clamped = 0;
  for (std::int64_t k = 0; k < 10'000; ++k) {
    const std::int64_t t = clock.trigger_ns(k);
    const std::int64_t off = t - k * period;
    EXPECT_LT(std::llabs(off), period / 4) << k;
    if (std::llabs(off) >= period / 4 - 1) ++clamped;
    if (k > 0) {
      EXPECT_GT(t, clock.trigger_ns(k - 1)) << k;
    }
  }
  EXPECT_GT(clamped, 5'000);  // the clamp really was exercised
}

TEST(TriggerClock, AgreesWithTheRecordingTriggerSchedule) {
  SceneConfig s = scene_at(200.0, 20'000.0, 11);
  s.throws = 1;
  const std::vector<Throw> throws = generate_throws(s, DartGeometry{});
  const std::vector<TriggerEvent> schedule = trigger_schedule(s, throws);
  ASSERT_GT(schedule.size(), 10u);
  const std::int64_t first_nominal = throws.front().release_ns - 100'000'000;
  const TriggerClock clock(s, 0, first_nominal);
  for (const TriggerEvent& e : schedule) EXPECT_EQ(clock.trigger_ns(e.seq), e.t_ns) << e.seq;
}

}  // namespace
}  // namespace dartcatch::sim
