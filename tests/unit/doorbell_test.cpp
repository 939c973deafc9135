// The futex doorbell: a ring before the wait is not lost, a wait without a ring times out, and
// a ring from another thread wakes the sleeper; the wake-ahead wait polls around an expected
// ring.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "dartcatch/rt/pipeline/doorbell.hpp"
#include "dartcatch/rt/runtime/clock.hpp"

namespace dartcatch::rt {
namespace {

TEST(Doorbell, ARingBeforeTheWaitIsNotLost) {
  Doorbell bell;
  bell.ring();
  EXPECT_TRUE(bell.wait(1'000'000'000));
  EXPECT_FALSE(bell.wait(1'000'000)) << "nothing new: times out";
}

TEST(Doorbell, ARingFromAnotherThreadWakesTheSleeper) {
  Doorbell bell;
  std::atomic<int> woken{0};
  std::thread sleeper([&] {
    for (int i = 0; i < 100; ++i) woken += bell.wait(2'000'000'000) ? 1 : 0;
  });
  int rung = 0;
  while (woken.load() < 100) {
    bell.ring();
    ++rung;
    std::this_thread::sleep_for(std::chrono::microseconds(50));
    ASSERT_LT(rung, 1'000'000);
  }
  sleeper.join();
  EXPECT_EQ(woken.load(), 100);
}

// wait_expecting: whether the ring comes while it sleeps, while it polls, or not at all, the
// ring is reported exactly once and no ring is invented.
TEST(Doorbell, WaitExpectingSeesARingInTheSleepAndInThePollPhase) {
  for (const std::int64_t ring_after_ns : {1'000'000LL, 20'000'000LL}) {
    SCOPED_TRACE(ring_after_ns);
    Doorbell bell;
    const std::int64_t start = monotonic_ns();
    const std::int64_t expected = start + 20'000'000;  // polls from 18 ms to 22 ms
    std::thread ringer([&] {
      std::this_thread::sleep_for(std::chrono::nanoseconds(ring_after_ns));
      bell.ring();
    });
    EXPECT_TRUE(bell.wait_expecting(expected, 2'000'000, 2'000'000'000));
    ringer.join();
    EXPECT_GE(monotonic_ns() - start, ring_after_ns) << "returned before the ring";
    EXPECT_FALSE(bell.wait(0)) << "the ring was reported once";
  }
}

TEST(Doorbell, WaitExpectingWithoutARingTimesOutAfterPollingAndAPastExpectationPollsAtOnce) {
  Doorbell bell;
  const std::int64_t start = monotonic_ns();
  EXPECT_FALSE(bell.wait_expecting(start + 5'000'000, 1'000'000, 30'000'000));
  EXPECT_GE(monotonic_ns() - start, 30'000'000) << "slept out the whole timeout";
  bell.ring();
  EXPECT_TRUE(bell.wait_expecting(start, 1'000'000, 1'000'000'000)) << "a ring already there";
  const std::int64_t again = monotonic_ns();
  EXPECT_FALSE(bell.wait_expecting(again - 10'000'000, 1'000'000, 5'000'000));
  EXPECT_GE(monotonic_ns() - again, 5'000'000);
}

}  // namespace
}  // namespace dartcatch::rt
