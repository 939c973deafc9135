// The GPIO trigger's logic that needs no kernel: the pulse schedule (no drift, skipped and late
// slots, the minimum low time) and the read-back matching of pulses and edges.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "dartcatch/drivers/trigger/gpio_edge_matcher.hpp"
#include "dartcatch/drivers/trigger/gpio_pulse_schedule.hpp"

namespace dt = dartcatch::trigger;

namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(GpioPulseSchedule, RisesAreComputedFromTheSlotSoTheyDoNotDrift) {
  // 3 Hz: the period is 333333333.33 ns; adding a rounded period would drift 1/3 ns a pulse.
  const dt::GpioPulseSchedule s(3.0, 1 * kMs, 0, 5'000);
  EXPECT_EQ(s.rise_ns(0), 5'000);
  EXPECT_EQ(s.rise_ns(1), 5'000 + 333'333'333);
  EXPECT_EQ(s.rise_ns(3), 5'000 + 1'000'000'000);
  EXPECT_EQ(s.rise_ns(3'000'000), 5'000 + 1'000'000'000'000'000);
  EXPECT_EQ(s.period_ns(), 333'333'333);
  EXPECT_EQ(s.half_period_ns(), 166'666'666);
}

TEST(GpioPulseSchedule, OffsetShiftsEveryRise) {
  const dt::GpioPulseSchedule s(100.0, 100'000, 2 * kMs, 1'000);
  EXPECT_EQ(s.rise_ns(0), 1'000 + 2 * kMs);
  EXPECT_EQ(s.rise_ns(5), 1'000 + 2 * kMs + 50 * kMs);
}

TEST(GpioPulseSchedule, OnTimeThreadWaitsForTheSlot) {
  const dt::GpioPulseSchedule s(100.0, 100'000, 0, 0);
  const auto n = s.next(4, s.rise_ns(4) - 3 * kMs, s.rise_ns(3) + 100'000);
  EXPECT_EQ(n.slot, 4U);
  EXPECT_EQ(n.skipped, 0U);
  EXPECT_EQ(n.wake_ns, s.rise_ns(4));
}

TEST(GpioPulseSchedule, SlotLessThanAPeriodBehindIsMadeAndLateOnlyPastHalfAPeriod) {
  const dt::GpioPulseSchedule s(100.0, 100'000, 0, 0);
  const auto n = s.next(2, s.rise_ns(2) + 7 * kMs, s.rise_ns(1) + 100'000);
  EXPECT_EQ(n.slot, 2U);
  EXPECT_EQ(n.skipped, 0U);
  EXPECT_EQ(n.wake_ns, s.rise_ns(2));  // in the past: made at once
  EXPECT_TRUE(s.late(2, s.rise_ns(2) + 7 * kMs));
  EXPECT_FALSE(s.late(2, s.rise_ns(2) + 4 * kMs));
  EXPECT_FALSE(s.late(2, s.rise_ns(2) + 5 * kMs));  // exactly half a period: not more than it
}

TEST(GpioPulseSchedule, StalledThreadSkipsTheSlotsItMissedAndKeepsTheGrid) {
  const dt::GpioPulseSchedule s(100.0, 100'000, 0, 0);
  const auto n = s.next(1, s.rise_ns(4) + 6 * kMs, s.rise_ns(0) + 100'000);
  EXPECT_EQ(n.slot, 4U);  // 6 ms behind slot 4, 16 ms behind slot 3
  EXPECT_EQ(n.skipped, 3U);
  EXPECT_EQ(n.wake_ns, s.rise_ns(4));
  // A stall of a million periods lands on the grid too.
  const auto far = s.next(0, s.rise_ns(1'000'000) + 2 * kMs, 0);
  EXPECT_EQ(far.slot, 1'000'000U);
  EXPECT_EQ(far.skipped, 1'000'000U);
  // Exactly one period behind is skipped; just under is not.
  EXPECT_EQ(s.next(7, s.rise_ns(7) + s.period_ns(), 0).slot, 8U);
  EXPECT_EQ(s.next(7, s.rise_ns(7) + s.period_ns() - 1, 0).slot, 7U);
}

TEST(GpioPulseSchedule, RiseWaitsForHalfTheNominalLowTimeAfterALateFall) {
  const dt::GpioPulseSchedule s(100.0, 4 * kMs, 0, 0);  // nominal low time 6 ms
  const std::int64_t fall = s.rise_ns(3) - 1 * kMs;   // the previous pulse ended late
  const auto n = s.next(3, fall, fall);
  EXPECT_EQ(n.slot, 3U);
  EXPECT_EQ(n.wake_ns, fall + 3 * kMs);
}

// Records what the matcher decided, in order.
struct Recorder final : dt::GpioEdgeMatcher::Sink {
  struct Decision {
    bool matched;
    std::uint64_t sequence;
    std::int64_t edge_ns;
  };
  std::vector<Decision> decisions;
  void matched(std::uint64_t sequence, std::int64_t edge_ns, std::int64_t) override { decisions.push_back({true, sequence, edge_ns}); }
  void missing(std::uint64_t sequence) override { decisions.push_back({false, sequence, 0}); }
  std::string text() const {
    std::string out;
    for (const Decision& d : decisions) out += (d.matched ? "m" : "x") + std::to_string(d.sequence) + " ";
    return out;
  }
};

constexpr std::int64_t kPeriod = 10 * kMs;
constexpr std::int64_t kHalf = kPeriod / 2;

TEST(GpioEdgeMatcher, OneEdgePerPulseGivesEverySequenceWithItsEdgeTime) {
  dt::GpioEdgeMatcher m(kHalf);
  Recorder r;
  for (std::uint64_t k = 0; k < 5; ++k) {
    const std::int64_t c = static_cast<std::int64_t>(k) * kPeriod;
    m.pulse(k, c, r);
    m.edge(c + 20'000 + static_cast<std::int64_t>(k), r);
  }
  m.flush(r);
  EXPECT_EQ(r.text(), "m0 m1 m2 m3 m4 ");
  EXPECT_EQ(r.decisions[3].edge_ns, 3 * kPeriod + 20'003);
  EXPECT_EQ(m.spurious_edges(), 0U);
}

TEST(GpioEdgeMatcher, MissingEdgeIsAGapDecidedBeforeTheNextPulseIsMatched) {
  dt::GpioEdgeMatcher m(kHalf);
  Recorder r;
  for (std::uint64_t k = 0; k < 4; ++k) {
    const std::int64_t c = static_cast<std::int64_t>(k) * kPeriod;
    m.pulse(k, c, r);
    if (k != 2) m.edge(c + 50'000, r);
  }
  m.flush(r);
  EXPECT_EQ(r.text(), "m0 m1 x2 m3 ");
  EXPECT_EQ(m.spurious_edges(), 0U);
}

TEST(GpioEdgeMatcher, SecondEdgeInAWindowIsSpuriousAndDoesNotShiftTheSequence) {
  dt::GpioEdgeMatcher m(kHalf);
  Recorder r;
  m.pulse(0, 0, r);
  m.edge(10'000, r);
  m.pulse(1, kPeriod, r);
  m.edge(kPeriod + 10'000, r);
  m.edge(kPeriod + 30'000, r);  // bounce or crosstalk
  m.pulse(2, 2 * kPeriod, r);
  m.edge(2 * kPeriod + 10'000, r);
  m.flush(r);
  EXPECT_EQ(r.text(), "m0 m1 m2 ");
  EXPECT_EQ(r.decisions[1].edge_ns, kPeriod + 10'000);
  EXPECT_EQ(m.spurious_edges(), 1U);
}

TEST(GpioEdgeMatcher, EdgesOutsideEveryWindowAreSpurious) {
  dt::GpioEdgeMatcher m(kHalf);
  Recorder r;
  m.edge(-5, r);  // before any pulse
  m.pulse(0, 0, r);
  m.edge(kHalf + 1'000, r);  // after pulse 0's window, before pulse 1: pulse 0 has no edge
  m.pulse(1, kPeriod, r);
  m.edge(kPeriod - 1, r);  // stamped before pulse 1 was commanded
  m.edge(kPeriod + 1, r);
  m.flush(r);
  EXPECT_EQ(r.text(), "x0 m1 ");
  EXPECT_EQ(m.spurious_edges(), 3U);
}

TEST(GpioEdgeMatcher, WindowClosesByTimeAndAnEdgeReadAfterThatIsSpurious) {
  dt::GpioEdgeMatcher m(kHalf);
  Recorder r;
  m.pulse(0, 0, r);
  m.expire(kHalf + kHalf - 1, r);
  EXPECT_EQ(r.text(), "");
  m.expire(kHalf + kHalf, r);
  EXPECT_EQ(r.text(), "x0 ");
  m.edge(1'000, r);  // stamped inside pulse 0's window, delivered too late
  EXPECT_EQ(m.spurious_edges(), 1U);
  EXPECT_EQ(m.open_windows(), 0U);
}

TEST(GpioEdgeMatcher, LatePulseCutsThePreviousWindowShort) {
  dt::GpioEdgeMatcher m(kHalf);
  Recorder r;
  m.pulse(0, 0, r);
  m.pulse(1, 3 * kMs, r);    // commanded soon after pulse 0 (pulse 0's edge never came)
  m.edge(4 * kMs, r);        // inside pulse 0's nominal window, but after pulse 1 was commanded
  m.flush(r);
  EXPECT_EQ(r.text(), "x0 m1 ");
  EXPECT_EQ(m.spurious_edges(), 0U);
}

TEST(GpioEdgeMatcher, SkippedSequencesAndFlushOfOpenWindows) {
  dt::GpioEdgeMatcher m(kHalf);
  Recorder r;
  m.pulse(0, 0, r);
  m.edge(1, r);
  m.pulse(3, 3 * kPeriod, r);
  m.flush(r);
  EXPECT_EQ(r.text(), "m0 x3 ");
}

TEST(GpioEdgeMatcher, MoreOpenWindowsThanItHoldsClosesTheOldest) {
  dt::GpioEdgeMatcher m(kHalf);
  Recorder r;
  for (std::uint64_t k = 0; k < 10; ++k) m.pulse(k, static_cast<std::int64_t>(k) * kPeriod, r);
  EXPECT_EQ(r.text(), "x0 x1 ");  // holds 8
  EXPECT_EQ(m.open_windows(), 8U);
}

// Random runs: each pulse's edge comes or not, with jitter, and spurious edges are sprinkled
// between pulses and after matched edges. Every pulse is decided once, in order; every
// spurious edge is counted; the matched edges are the ones the pulses got.
TEST(GpioEdgeMatcher, RandomRunsAccountForEveryPulseAndEveryEdge) {
  std::mt19937_64 rng(20261216);
  for (int run = 0; run < 200; ++run) {
    dt::GpioEdgeMatcher m(kHalf);
    Recorder r;
    std::vector<std::int64_t> expected_edge;  // -1: missing
    std::uint64_t extras = 0;
    std::int64_t c = 0;
    std::uint64_t seq = 0;
    const int pulses = 50;
    for (int k = 0; k < pulses; ++k) {
      seq += 1 + (rng() % 10 == 0 ? rng() % 3 : 0);  // some skipped slots
      c += kPeriod * static_cast<std::int64_t>(1 + rng() % 2) + static_cast<std::int64_t>(rng() % kMs);
      m.pulse(seq, c, r);
      // The next pulse comes at least a period later; extra edges stay 1 ms before that.
      std::int64_t extra_from = c + kHalf;  // no edge: an extra one goes between the windows
      if (rng() % 5 != 0) {
        const std::int64_t t = c + static_cast<std::int64_t>(rng() % (kHalf - 10'000));
        m.edge(t, r);
        expected_edge.push_back(t);
        extra_from = t + 1;  // an edge: an extra one may also fall in its window
      } else {
        expected_edge.push_back(-1);
      }
      if (rng() % 4 == 0) {
        const std::int64_t span = c + kPeriod - kMs - extra_from;
        m.edge(extra_from + static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(span)), r);
        ++extras;
      }
      if (rng() % 3 == 0) m.expire(c + static_cast<std::int64_t>(rng() % kPeriod), r);
    }
    m.flush(r);
    ASSERT_EQ(r.decisions.size(), static_cast<std::size_t>(pulses)) << "run " << run;
    std::uint64_t previous = 0;
    for (int k = 0; k < pulses; ++k) {
      const auto& d = r.decisions[static_cast<std::size_t>(k)];
      if (k > 0) {
        ASSERT_GT(d.sequence, previous) << "run " << run;
      }
      previous = d.sequence;
      ASSERT_EQ(d.matched, expected_edge[static_cast<std::size_t>(k)] >= 0) << "run " << run << " pulse " << k;
      if (d.matched) {
        ASSERT_EQ(d.edge_ns, expected_edge[static_cast<std::size_t>(k)]) << "run " << run << " pulse " << k;
      }
    }
    ASSERT_EQ(m.spurious_edges(), extras) << "run " << run;
  }
}

}  // namespace
