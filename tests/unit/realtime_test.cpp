// RT set-up: every step either takes effect (read back from the kernel) or says why not.
// Each test runs in a thread of its own so the test runner's thread keeps its settings.
#include "dartcatch/rt/runtime/realtime.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <string>
#include <thread>

namespace dartcatch::rt {
namespace {

template <class F>
void in_thread(F&& body) {
  std::thread thread(std::forward<F>(body));
  thread.join();
}

bool any_warning_contains(const SetupOutcome& outcome, const std::string& text) {
  for (const auto& warning : outcome.warnings) {
    if (warning.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(Realtime, AvailableCpusMatchesTheAffinityMask) {
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  EXPECT_EQ(available_cpus(), CPU_COUNT(&set));
  EXPECT_GE(available_cpus(), 1);
}

TEST(Realtime, NameIsAppliedAndTruncatedTo15Characters) {
  in_thread([] {
    const SetupOutcome outcome = place_this_thread({"dc-a-rather-long-thread-name", 0, {}});
    char name[32] = {};
    ASSERT_EQ(pthread_getname_np(pthread_self(), name, sizeof name), 0);
    EXPECT_EQ(std::string(name), "dc-a-rather-lon");
    EXPECT_TRUE(outcome.ok) << (outcome.warnings.empty() ? "" : outcome.warnings.front());
  });
}

TEST(Realtime, AffinityToTheFirstAllowedCpuIsApplied) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  ASSERT_EQ(sched_getaffinity(0, sizeof allowed, &allowed), 0);
  int first = 0;
  while (!CPU_ISSET(first, &allowed)) ++first;  // CPU 0 unless a taskset says otherwise
  in_thread([first] {
    const SetupOutcome outcome = place_this_thread({"dc-pin", 0, {first}});
    EXPECT_TRUE(outcome.ok) << (outcome.warnings.empty() ? "" : outcome.warnings.front());
    cpu_set_t now;
    CPU_ZERO(&now);
    ASSERT_EQ(sched_getaffinity(0, sizeof now, &now), 0);
    EXPECT_EQ(CPU_COUNT(&now), 1);
    EXPECT_TRUE(CPU_ISSET(first, &now));
  });
}

TEST(Realtime, AnInvalidCpuIsSkippedWithAWarning) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  ASSERT_EQ(sched_getaffinity(0, sizeof allowed, &allowed), 0);
  int first = 0;
  while (!CPU_ISSET(first, &allowed)) ++first;
  in_thread([first] {
    const SetupOutcome outcome = place_this_thread({"dc-pin", 0, {4096, first}});
    EXPECT_FALSE(outcome.ok);
    EXPECT_TRUE(any_warning_contains(outcome, "CPU 4096")) << outcome.warnings.size();
    cpu_set_t now;
    CPU_ZERO(&now);
    ASSERT_EQ(sched_getaffinity(0, sizeof now, &now), 0);
    EXPECT_EQ(CPU_COUNT(&now), 1);  // the valid CPU was still applied
    EXPECT_TRUE(CPU_ISSET(first, &now));
  });
}

TEST(Realtime, OnlyInvalidCpusKeepTheCurrentAffinity) {
  cpu_set_t before;
  CPU_ZERO(&before);
  ASSERT_EQ(sched_getaffinity(0, sizeof before, &before), 0);
  in_thread([&before] {
    const SetupOutcome outcome = place_this_thread({"dc-pin", 0, {4096, -1}});
    EXPECT_FALSE(outcome.ok);
    EXPECT_TRUE(any_warning_contains(outcome, "CPU -1"));
    EXPECT_TRUE(any_warning_contains(outcome, "keeping the current affinity"));
    cpu_set_t now;
    CPU_ZERO(&now);
    ASSERT_EQ(sched_getaffinity(0, sizeof now, &now), 0);
    EXPECT_TRUE(CPU_EQUAL(&now, &before));
  });
}

// Root (or CAP_SYS_NICE / RLIMIT_RTPRIO) gets SCHED_FIFO; anyone else a warning. Either is
// right, but the outcome must agree with what the kernel reports.
TEST(Realtime, FifoPriorityIsAppliedOrWarnedAbout) {
  in_thread([] {
    const SetupOutcome outcome = place_this_thread({"dc-fifo", 10, {}});
    int policy = -1;
    sched_param param{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &param), 0);
    if (outcome.ok) {
      EXPECT_EQ(policy, SCHED_FIFO);
      EXPECT_EQ(param.sched_priority, 10);
      EXPECT_TRUE(outcome.warnings.empty());
    } else {
      EXPECT_EQ(policy, SCHED_OTHER);
      EXPECT_TRUE(any_warning_contains(outcome, "SCHED_FIFO priority 10 not permitted")) << outcome.warnings.front();
    }
  });
}

TEST(Realtime, PriorityZeroMeansTheNormalScheduler) {
  in_thread([] {
    (void)place_this_thread({"dc-fifo", 10, {}});  // may or may not be permitted
    const SetupOutcome outcome = place_this_thread({"dc-normal", 0, {}});
    EXPECT_TRUE(outcome.ok) << (outcome.warnings.empty() ? "" : outcome.warnings.front());
    int policy = -1;
    sched_param param{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &param), 0);
    EXPECT_EQ(policy, SCHED_OTHER);
  });
}

TEST(Realtime, AnOutOfRangePriorityIsClampedWithAWarning) {
  in_thread([] {
    const SetupOutcome outcome = place_this_thread({"dc-clamp", 150, {}});
    EXPECT_FALSE(outcome.ok);
    EXPECT_TRUE(any_warning_contains(outcome, "priority 150 is outside 0..99; using 99"));
    int policy = -1;
    sched_param param{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &param), 0);
    if (policy == SCHED_FIFO) {
      EXPECT_EQ(param.sched_priority, 99);
    } else {
      EXPECT_TRUE(any_warning_contains(outcome, "SCHED_FIFO priority 99 not permitted"));
    }
  });
  in_thread([] {
    const SetupOutcome outcome = place_this_thread({"dc-clamp", -5, {}});
    EXPECT_TRUE(any_warning_contains(outcome, "priority -5 is outside 0..99; using 0"));
    int policy = -1;
    sched_param param{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &param), 0);
    EXPECT_EQ(policy, SCHED_OTHER);
  });
}

TEST(Realtime, LockAndPrefaultReturnsOkOrSaysWhy) {
  in_thread([] {
    const SetupOutcome outcome = lock_and_prefault_memory(128 * 1024, 1 << 20);
    EXPECT_EQ(outcome.ok, outcome.warnings.empty());
    if (!outcome.ok) {
      // The only thing that may fail here is the lock, and its message names the remedy.
      EXPECT_TRUE(any_warning_contains(outcome, "mlockall")) << outcome.warnings.front();
      EXPECT_TRUE(any_warning_contains(outcome, "RLIMIT_MEMLOCK")) << outcome.warnings.front();
    }
  });
  munlockall();  // the rest of the test binary need not run locked
}

TEST(Realtime, StackPrefaultBeyondTheStackIsLimitedNotACrash) {
  in_thread([] {
    const SetupOutcome outcome = lock_and_prefault_memory(1ull << 40, 0);
    EXPECT_FALSE(outcome.ok);
    EXPECT_TRUE(any_warning_contains(outcome, "stack pre-fault limited"));
  });
  munlockall();
}

}  // namespace
}  // namespace dartcatch::rt
