// The futex doorbell: a ring before the wait is not lost, a wait without a ring times out, and
// a ring from another thread wakes the sleeper.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "dartcatch/rt/pipeline/doorbell.hpp"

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

}  // namespace
}  // namespace dartcatch::rt
