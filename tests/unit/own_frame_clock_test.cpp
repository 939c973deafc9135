// When a detector worker expects its next frame: one trigger period after its last frame arrived
// when it handles every trigger, more when the frame split skips triggers, unknown until two
// triggers have been seen.
#include <gtest/gtest.h>

#include "dartcatch/rt/pipeline/own_frame_clock.hpp"

namespace dartcatch::rt {
namespace {

constexpr std::int64_t kPeriod = 10'000'000;

TEST(OwnFrameClock, FramesGoToWorkerSequenceTimesCamerasPlusCameraModWorkers) {
  EXPECT_EQ(worker_of_frame(0, 0, 2, 2), 0);
  EXPECT_EQ(worker_of_frame(7, 1, 2, 2), 1);  // every frame of camera 1 goes to worker 1
  EXPECT_EQ(worker_of_frame(1, 1, 2, 3), 0);  // f = 3
  EXPECT_EQ(worker_of_frame(3, 0, 2, 3), 0);  // f = 6
  EXPECT_EQ(worker_of_frame(2, 1, 2, 3), 2);  // f = 5
  EXPECT_EQ(worker_of_frame(123, 1, 2, 1), 0);
}

TEST(OwnFrameClock, UnknownUntilTwoTriggersThenOnePeriodAfterTheLastArrival) {
  OwnFrameClock clock(/*worker=*/1, /*cameras=*/2, /*workers=*/2);  // camera 1's frames
  EXPECT_FALSE(clock.known());
  clock.saw(5, 5 * kPeriod, 5 * kPeriod + 2'000'000);
  EXPECT_FALSE(clock.known()) << "one trigger gives no period";
  clock.saw(6, 6 * kPeriod + 7'000, 6 * kPeriod + 2'100'000);
  ASSERT_TRUE(clock.known());
  EXPECT_EQ(clock.next_ns(), 6 * kPeriod + 2'100'000 + (kPeriod + 7'000));
}

TEST(OwnFrameClock, AFrameSeenAgainForTheSameTriggerKeepsThePeriod) {
  OwnFrameClock clock(0, 2, 1);  // one worker: both cameras' frames, two per trigger
  clock.saw(1, kPeriod, kPeriod + 100);
  clock.saw(2, 2 * kPeriod, 2 * kPeriod + 100);
  clock.saw(2, 2 * kPeriod, 2 * kPeriod + 300);  // the other camera, same trigger
  ASSERT_TRUE(clock.known());
  EXPECT_EQ(clock.next_ns(), 2 * kPeriod + 300 + kPeriod);
}

TEST(OwnFrameClock, MissedTriggersGiveThePeriodNotTheGap) {
  OwnFrameClock clock(0, 2, 2);
  clock.saw(10, 10 * kPeriod, 10 * kPeriod + 50);
  clock.saw(13, 13 * kPeriod, 13 * kPeriod + 50);  // 11 and 12 never came
  EXPECT_EQ(clock.next_ns(), 13 * kPeriod + 50 + kPeriod);
}

TEST(OwnFrameClock, SkipsTheTriggersTheSplitGivesToOtherWorkers) {
  // Three workers, two cameras: frame f = 2 * sequence + camera goes to worker f mod 3.
  // Worker 0 gets f = 0, 3, 6, 9, ...: sequences 0, 1, 3, 4, 6, ...
  OwnFrameClock clock(0, 2, 3);
  clock.saw(0, 0, 500);
  clock.saw(1, kPeriod, kPeriod + 500);  // f = 3
  EXPECT_EQ(clock.next_ns(), kPeriod + 500 + 2 * kPeriod) << "next is f = 6, sequence 3";
  clock.saw(3, 3 * kPeriod, 3 * kPeriod + 500);
  EXPECT_EQ(clock.next_ns(), 3 * kPeriod + 500 + kPeriod) << "next is f = 9, sequence 4";
}

}  // namespace
}  // namespace dartcatch::rt
