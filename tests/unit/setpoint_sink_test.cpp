// InProcessSink: latest-value semantics on one thread, exact counting, no allocation, and a
// two-thread stress run in which no taken setpoint may be torn or older than one taken before.
#include <gtest/gtest.h>

#include <thread>

#include "allocation_counter.hpp"
#include "dartcatch/drivers/setpoint/setpoint_sink.hpp"

namespace {

using dartcatch::setpoint::InProcessSink;
using dartcatch::setpoint::Setpoint;

// Every field is a function of the sequence, so a torn copy (words from two setpoints) shows.
Setpoint make_setpoint(std::uint32_t sequence) {
  Setpoint s;
  s.sequence = sequence;
  s.track_id = sequence * 7U + 1U;
  s.trigger_sequence = static_cast<std::int64_t>(sequence) * 3 - 5;
  s.made_ns = static_cast<std::int64_t>(sequence) * 1000 + 17;
  s.t_impact_ns = -static_cast<std::int64_t>(sequence) * 11;
  s.x_m = sequence * 0.5;
  s.y_m = -static_cast<double>(sequence) * 0.25;
  s.cov_xx = sequence + 0.125;
  s.cov_xy = sequence - 0.375;
  s.cov_yy = sequence * 2.0;
  return s;
}

void expect_consistent(const Setpoint& s) {
  const Setpoint expected = make_setpoint(s.sequence);
  EXPECT_EQ(s.track_id, expected.track_id);
  EXPECT_EQ(s.trigger_sequence, expected.trigger_sequence);
  EXPECT_EQ(s.made_ns, expected.made_ns);
  EXPECT_EQ(s.t_impact_ns, expected.t_impact_ns);
  EXPECT_EQ(s.x_m, expected.x_m);
  EXPECT_EQ(s.y_m, expected.y_m);
  EXPECT_EQ(s.cov_xx, expected.cov_xx);
  EXPECT_EQ(s.cov_xy, expected.cov_xy);
  EXPECT_EQ(s.cov_yy, expected.cov_yy);
}

TEST(InProcessSink, EmptyUntilOffered) {
  InProcessSink sink;
  EXPECT_FALSE(sink.take().has_value());
  const auto c = sink.counters();
  EXPECT_EQ(c.offered, 0U);
  EXPECT_EQ(c.replaced, 0U);
  EXPECT_EQ(c.failed, 0U);
}

TEST(InProcessSink, TakesEachSetpointOnce) {
  InProcessSink sink;
  sink.offer(make_setpoint(5));
  const auto taken = sink.take();
  ASSERT_TRUE(taken.has_value());
  EXPECT_EQ(taken->sequence, 5U);
  expect_consistent(*taken);
  EXPECT_FALSE(sink.take().has_value());  // taken already
  EXPECT_EQ(sink.counters().offered, 1U);
  EXPECT_EQ(sink.counters().replaced, 0U);
}

TEST(InProcessSink, NewerReplacesWaiting) {
  InProcessSink sink;
  sink.offer(make_setpoint(1));
  sink.offer(make_setpoint(2));
  sink.offer(make_setpoint(3));
  const auto taken = sink.take();
  ASSERT_TRUE(taken.has_value());
  EXPECT_EQ(taken->sequence, 3U);
  expect_consistent(*taken);
  EXPECT_FALSE(sink.take().has_value());
  // A taken setpoint overwritten later is not "replaced": only 1 and 2 were.
  sink.offer(make_setpoint(4));
  EXPECT_EQ(sink.counters().offered, 4U);
  EXPECT_EQ(sink.counters().replaced, 2U);
  EXPECT_EQ(sink.take()->sequence, 4U);
}

TEST(InProcessSink, OfferAndTakeDoNotAllocate) {
  InProcessSink sink;
  sink.offer(make_setpoint(0));
  (void)sink.take();
  const long before = dartcatch::test::allocation_count();
  std::uint64_t sum = 0;
  for (std::uint32_t i = 1; i <= 10'000; ++i) {
    sink.offer(make_setpoint(i));
    if (i % 3 == 0) sum += sink.take()->sequence;
  }
  EXPECT_EQ(dartcatch::test::allocation_count() - before, 0);
  EXPECT_GT(sum, 0U);
}

TEST(InProcessSink, TwoThreadStressNeverTornNeverBackwards) {
  constexpr std::uint32_t kOffers = 1'000'000;
  InProcessSink sink;
  std::atomic<bool> writer_done{false};
  std::thread writer([&] {
    for (std::uint32_t i = 1; i <= kOffers; ++i) sink.offer(make_setpoint(i));
    writer_done.store(true, std::memory_order_release);
  });

  std::uint64_t taken = 0, torn = 0, backwards = 0;
  std::uint32_t last = 0;
  const auto check = [&](const Setpoint& s) {
    ++taken;
    const Setpoint expected = make_setpoint(s.sequence);
    const bool consistent = s.track_id == expected.track_id && s.trigger_sequence == expected.trigger_sequence &&
                            s.made_ns == expected.made_ns && s.t_impact_ns == expected.t_impact_ns &&
                            s.x_m == expected.x_m && s.y_m == expected.y_m && s.cov_xx == expected.cov_xx &&
                            s.cov_xy == expected.cov_xy && s.cov_yy == expected.cov_yy;
    if (!consistent) ++torn;
    if (s.sequence <= last) ++backwards;
    last = s.sequence;
  };
  while (!writer_done.load(std::memory_order_acquire)) {
    if (const auto s = sink.take()) check(*s);
  }
  writer.join();
  while (const auto s = sink.take()) check(*s);

  EXPECT_EQ(torn, 0U);
  EXPECT_EQ(backwards, 0U);
  EXPECT_EQ(last, kOffers);  // the newest setpoint is never lost
  const auto c = sink.counters();
  EXPECT_EQ(c.offered, kOffers);
  EXPECT_EQ(c.offered, taken + c.replaced);
  EXPECT_EQ(c.failed, 0U);
}

}  // namespace
