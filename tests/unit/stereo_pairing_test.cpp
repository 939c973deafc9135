// Stereo pairing with a bounded wait: complete pairs go at once, a lone frame goes after the
// wait or when a newer trigger is complete, late frames are dropped and counted, order holds.
#include <gtest/gtest.h>

#include "dartcatch/rt/pipeline/stereo_pairing.hpp"

namespace dartcatch::rt {
namespace {

constexpr std::int64_t kWait = 4'000'000;

DetectionMessage frame(std::int64_t seq, int camera) {
  DetectionMessage m;
  m.trigger_sequence = seq;
  m.camera = camera;
  m.usable = true;
  m.times.trigger_ns = 1'000'000'000 + seq * 10'000'000;
  return m;
}

TEST(StereoPairing, ACompletePairIsDueAtOnce) {
  StereoPairing p(2, kWait);
  p.add(frame(5, 0), 0);
  EXPECT_EQ(p.next_due(0), nullptr) << "its partner may still come";
  p.add(frame(5, 1), 100);
  const PairedTrigger* t = p.next_due(100);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->trigger_sequence, 5);
  EXPECT_EQ(t->cameras_present, 2);
  EXPECT_EQ(t->trigger_ns, 1'050'000'000);
  p.pop();
  EXPECT_EQ(p.pending(), 0);
  EXPECT_EQ(p.counters().released, 1u);
  EXPECT_EQ(p.counters().released_partial, 0u);
}

TEST(StereoPairing, ALoneFrameGoesWhenTheWaitRunsOut) {
  StereoPairing p(2, kWait);
  p.add(frame(7, 1), 1000);
  EXPECT_EQ(p.next_due(1000 + kWait - 1), nullptr);
  ASSERT_TRUE(p.next_deadline());
  EXPECT_EQ(*p.next_deadline(), 1000 + kWait);
  const PairedTrigger* t = p.next_due(1000 + kWait);
  ASSERT_NE(t, nullptr);
  EXPECT_FALSE(t->present[0]);
  EXPECT_TRUE(t->present[1]);
  p.pop();
  EXPECT_EQ(p.counters().released_partial, 1u);
}

TEST(StereoPairing, ANewerCompleteTriggerReleasesAnOlderLoneFrameWithoutWaiting) {
  StereoPairing p(2, kWait);
  p.add(frame(1, 0), 0);  // camera 1's frame 1 was lost
  p.add(frame(2, 0), 10);
  p.add(frame(2, 1), 20);
  const PairedTrigger* t = p.next_due(30);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->trigger_sequence, 1) << "oldest first";
  p.pop();
  t = p.next_due(30);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->trigger_sequence, 2);
}

TEST(StereoPairing, FramesArrivingOutOfOrderAreReleasedInSequenceOrder) {
  StereoPairing p(2, kWait);
  p.add(frame(4, 1), 0);
  p.add(frame(3, 0), 1);
  p.add(frame(4, 0), 2);
  p.add(frame(3, 1), 3);
  std::vector<std::int64_t> order;
  while (const PairedTrigger* t = p.next_due(4)) {
    order.push_back(t->trigger_sequence);
    EXPECT_EQ(t->cameras_present, 2);
    p.pop();
  }
  EXPECT_EQ(order, (std::vector<std::int64_t>{3, 4}));
}

TEST(StereoPairing, AFrameLaterThanItsReleasedTriggerIsDroppedAndCounted) {
  StereoPairing p(2, kWait);
  EXPECT_EQ(p.add(frame(9, 0), 0), PairingAdd::added);
  ASSERT_NE(p.next_due(kWait), nullptr);
  p.pop();
  EXPECT_EQ(p.add(frame(9, 1), kWait + 1), PairingAdd::late);  // the late partner: the caller can log it
  EXPECT_EQ(p.pending(), 0);
  EXPECT_EQ(p.counters().late_frames_dropped, 1u);
}

TEST(StereoPairing, DuplicatesAndOverflowAreCountedNotKept) {
  StereoPairing p(2, kWait);
  p.add(frame(1, 0), 0);
  EXPECT_EQ(p.add(frame(1, 0), 0), PairingAdd::duplicate);
  EXPECT_EQ(p.add(frame(1, 7), 0), PairingAdd::ignored);
  EXPECT_EQ(p.counters().duplicates_dropped, 1u);
  for (int s = 2; s < 2 + StereoPairing::kPending; ++s) p.add(frame(s, 0), 0);
  EXPECT_EQ(p.pending(), StereoPairing::kPending);
  EXPECT_EQ(p.counters().overflow_dropped, 1u);
  EXPECT_EQ(p.counters().overflow_frames_dropped, 1u) << "trigger 1 held one frame";
  const PairedTrigger* oldest = p.next_due(kWait);
  ASSERT_NE(oldest, nullptr);
  EXPECT_EQ(oldest->trigger_sequence, 2) << "the overflow released trigger 1";
}

TEST(StereoPairing, ThreeCamerasWaitForAllThree) {
  StereoPairing p(3, kWait);
  p.add(frame(1, 0), 0);
  p.add(frame(1, 2), 0);
  EXPECT_EQ(p.next_due(1), nullptr);
  p.add(frame(1, 1), 2);
  ASSERT_NE(p.next_due(2), nullptr);
  EXPECT_EQ(p.next_due(2)->cameras_present, 3);
}

}  // namespace
}  // namespace dartcatch::rt
