// TimestampMapper: camera clock -> host time and trigger sequence, from arrival and trigger
// bounds only.
#include <gtest/gtest.h>

#include "dartcatch/drivers/camera/timestamp_mapper.hpp"

namespace dartcatch::camera {
namespace {

class GridTimeline final : public TriggerTimeline {
 public:
  std::int64_t trigger_ns(std::int64_t s) const override { return 5'000'000'000 + s * period_ns() + (s % 3) * 7'000; }
  std::int64_t period_ns() const override { return 10'000'000; }
};

constexpr std::int64_t kCameraMinusHost = -1'700'000'000'000'000'000;  // wall clock vs monotonic
constexpr std::int64_t kDelay = 20'000;                                  // trigger -> exposure

TEST(TimestampMapper, PinsTriggersAndExposureAfterSettlingEvenWithSlowFirstFrames) {
  GridTimeline line;
  TimestampMapper m(&line);
  int certain = 0;
  for (std::int64_t seq = 0; seq < 100; ++seq) {
    const std::int64_t exposure = line.trigger_ns(seq) + kDelay;
    // The first frames come late (a start-up burst), later ones 2-3 ms after exposure.
    const std::int64_t latency = seq < 5 ? 14'000'000 : 2'000'000 + (seq % 5) * 200'000;
    const MappedFrame f = m.map(exposure + kCameraMinusHost, exposure + latency, 0);
    if (!f.certain) continue;
    ++certain;
    EXPECT_EQ(f.trigger_sequence, seq);
    EXPECT_EQ(f.trigger_ns, line.trigger_ns(seq));
    EXPECT_NEAR(static_cast<double>(f.exposure_start_ns), static_cast<double>(exposure), 20'000.0);
  }
  EXPECT_GT(certain, 50);
  EXPECT_TRUE(m.locked());
}

TEST(TimestampMapper, SkippedTriggersKeepTheirNumbers) {
  GridTimeline line;
  TimestampMapper m(&line);
  for (std::int64_t seq = 0; seq < 200; seq += (seq % 7 == 0 ? 3 : 1)) {
    const std::int64_t exposure = line.trigger_ns(seq) + kDelay;
    const MappedFrame f = m.map(exposure + kCameraMinusHost, exposure + 1'500'000, 0);
    if (f.certain) {
      EXPECT_EQ(f.trigger_sequence, seq);
    }
  }
}

TEST(TimestampMapper, WithoutATimelineCountsFramesByBlockIdAcrossTheWrap) {
  TimestampMapper m(nullptr);
  std::uint64_t id = 65533;
  std::int64_t expected = 0;
  for (int i = 0; i < 6; ++i) {
    const MappedFrame f = m.map(1'000'000'000 + i * 10'000'000, 2'000'000'000 + i * 10'000'000, id);
    EXPECT_EQ(f.trigger_sequence, expected);
    id = id == 65535 ? 1 : id + 1;
    ++expected;
  }
}

TEST(TimestampMapper, ACameraClockRestartIsRelearnt) {
  GridTimeline line;
  TimestampMapper m(&line);
  for (std::int64_t seq = 0; seq < 50; ++seq) {
    const std::int64_t exposure = line.trigger_ns(seq) + kDelay;
    m.map(exposure + kCameraMinusHost, exposure + 2'000'000, 0);
  }
  ASSERT_TRUE(m.locked());
  // The camera rebooted: its clock starts again near 0.
  int certain_right = 0;
  for (std::int64_t seq = 50; seq < 120; ++seq) {
    const std::int64_t exposure = line.trigger_ns(seq) + kDelay;
    const MappedFrame f = m.map(exposure - line.trigger_ns(50), exposure + 2'000'000, 0);
    if (f.certain) certain_right += f.trigger_sequence == seq;
    if (f.certain) {
      EXPECT_EQ(f.trigger_sequence, seq);
    }
  }
  EXPECT_GT(certain_right, 20);
}

TEST(TimestampMapper, ASynchronisedCameraClockNamesEveryFrameByItsOwnTimestampHoweverLateItArrives) {
  GridTimeline line;
  TimestampMapper m(&line);
  std::int64_t expected_frames = 0;
  for (std::int64_t seq = 0; seq < 200; seq += 1 + (seq % 7 == 3)) {  // some triggers missed
    const std::int64_t exposure = line.trigger_ns(seq) + kDelay;
    // Delivered 10-30 ms late (more than a period) throughout, in a varying order of lateness.
    const std::int64_t latency = 10'000'000 + ((seq * 7'919) % 20'000'000);
    const MappedFrame f = m.map_synchronised(exposure + kCameraMinusHost, -kCameraMinusHost, exposure + latency);
    EXPECT_TRUE(f.certain);
    EXPECT_EQ(f.trigger_sequence, seq);
    EXPECT_EQ(f.trigger_ns, line.trigger_ns(seq));
    EXPECT_EQ(f.exposure_start_ns, exposure);
    ++expected_frames;
  }
  EXPECT_GT(expected_frames, 150);
  EXPECT_TRUE(m.locked());
  EXPECT_EQ(m.offset_ns(), -kCameraMinusHost);
}

}  // namespace
}  // namespace dartcatch::camera
