// The USB trigger's clock-sync fit (firmware_host/clock_sync): offset and drift from ping
// exchanges with jitter, delayed exchanges and glitched stamps; the outliers are rejected, the
// residual is reported, and the truth lies within the bounds the fit states.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "dartcatch/firmware_host/clock_sync.hpp"

namespace {

using dartcatch::firmware_host::ClockSync;
using dartcatch::firmware_host::ClockSyncOptions;
using dartcatch::firmware_host::PingExchange;

// A device clock running `drift` fast with `offset` against the host: device = host*(1+D) + O.
struct TrueClock {
  double drift;
  double offset_ns;
  std::int64_t device_at(std::int64_t host_ns) const {
    return host_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(host_ns) * drift + offset_ns));
  }
  double host_at(std::int64_t device_ns) const { return (static_cast<double>(device_ns) - offset_ns) / (1.0 + drift); }
  // The fit's form, host = device * (1 + d) + o:
  double fit_drift() const { return 1.0 / (1.0 + drift) - 1.0; }
};

struct Injected {
  int delayed = 0;
  int glitched = 0;
};

// Exchanges every 100 ms from host time 5 s on. Each way takes 40-160 us; `delayed` of them
// wait 2-8 ms on one leg (a busy bus), `glitched` ones carry a stamp 1 ms off (a firmware
// interrupt that fired late) with a normal round trip.
Injected feed(ClockSync& sync, const TrueClock& clock, int count, double delayed_share, double glitched_share,
              std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::int64_t> leg(40'000, 160'000);
  std::uniform_int_distribution<std::int64_t> delay(2'000'000, 8'000'000);
  std::uniform_real_distribution<double> share(0.0, 1.0);
  Injected injected;
  for (int i = 0; i < count; ++i) {
    const std::int64_t send = 5'000'000'000 + static_cast<std::int64_t>(i) * 100'000'000;
    std::int64_t there = leg(rng);
    std::int64_t back = leg(rng);
    std::int64_t glitch = 0;
    const double u = share(rng);
    if (u < delayed_share) {
      (i % 2 == 0 ? there : back) += delay(rng);
      ++injected.delayed;
    } else if (u < delayed_share + glitched_share) {
      glitch = 1'000'000;
      ++injected.glitched;
    }
    sync.add(PingExchange{send, send + there + back, clock.device_at(send + there) + glitch});
  }
  return injected;
}

TEST(ClockSyncFit, RecoversOffsetAndDriftFromCleanExchanges) {
  const TrueClock clock{250e-6, 3.7e12};
  ClockSync sync;
  feed(sync, clock, 100, 0.0, 0.0, 1);
  const auto& fit = sync.fit();
  ASSERT_TRUE(fit.converged);
  EXPECT_EQ(fit.exchanges, 100u);
  EXPECT_EQ(fit.outliers, 0u);
  // Symmetric jitter of +-60 us per leg: the midpoint errs by ~35 us RMS.
  EXPECT_GT(fit.residual_ns, 5'000.0);
  EXPECT_LT(fit.residual_ns, 60'000.0);
  EXPECT_NEAR(fit.drift, clock.fit_drift(), fit.drift_bound);
  EXPECT_LT(fit.drift_bound, 100e-6);
  const std::int64_t centre = fit.centre_device_ns;
  EXPECT_NEAR(static_cast<double>(fit.to_host(centre)), clock.host_at(centre), fit.offset_bound_ns);
  // host = device * (1 + drift) + offset, literally:
  EXPECT_NEAR(static_cast<double>(centre) * (1.0 + fit.drift) + fit.offset_ns, clock.host_at(centre), fit.offset_bound_ns + 1000.0);
}

TEST(ClockSyncFit, RejectsDelayedAndGlitchedExchanges) {
  const TrueClock clock{-80e-6, -1.25e11};
  ClockSync sync;
  const Injected injected = feed(sync, clock, ClockSync::kCapacity, 0.15, 0.05, 7);
  ASSERT_GT(injected.delayed, 5);
  ASSERT_GT(injected.glitched, 1);
  const auto& fit = sync.fit();
  ASSERT_TRUE(fit.converged);
  // Every injected outlier is rejected; a few honest exchanges at the tails may be as well.
  EXPECT_GE(fit.outliers, static_cast<std::uint32_t>(injected.delayed + injected.glitched));
  EXPECT_LE(fit.outliers, static_cast<std::uint32_t>(injected.delayed + injected.glitched + 6));
  EXPECT_LT(fit.residual_ns, 60'000.0);  // the glitches (1 ms) are not in it
  EXPECT_LT(fit.max_kept_round_trip_ns, 400'000);  // nor the delayed ones
  EXPECT_NEAR(fit.drift, clock.fit_drift(), fit.drift_bound);
  EXPECT_NEAR(fit.drift, clock.fit_drift(), 5e-6);
  // Across the window, the mapping is within the stated bounds of the truth.
  for (std::int64_t host = 5'000'000'000; host < 17'000'000'000; host += 500'000'000) {
    const std::int64_t device = clock.device_at(host);
    const double bound = fit.offset_bound_ns + fit.drift_bound * std::fabs(static_cast<double>(device - fit.centre_device_ns));
    EXPECT_NEAR(static_cast<double>(fit.to_host(device)), clock.host_at(device), bound) << "host " << host;
  }
}

TEST(ClockSyncFit, WithoutRejectionTheOutliersWouldSpoilIt) {
  // The same data with rejection switched off (gate and floor wide open) fits visibly worse:
  // the rejection is what makes the previous test pass.
  const TrueClock clock{-80e-6, -1.25e11};
  ClockSyncOptions open;
  open.rtt_slack_ns = 1'000'000'000;
  open.residual_floor_ns = 1e12;
  ClockSync naive(open);
  feed(naive, clock, ClockSync::kCapacity, 0.15, 0.05, 7);
  ClockSync robust;
  feed(robust, clock, ClockSync::kCapacity, 0.15, 0.05, 7);
  EXPECT_EQ(naive.fit().outliers, 0u);
  // The glitched stamps (1 ms off, normal round trip) keep their full weight: ~sqrt(5%) x 1 ms.
  EXPECT_GT(naive.fit().residual_ns, 150'000.0);
  EXPECT_GT(naive.fit().residual_ns, 4.0 * robust.fit().residual_ns);
}

TEST(ClockSyncFit, OffsetOnlyUntilTheExchangesSpanTheWindow) {
  const TrueClock clock{100e-6, 42e9};
  ClockSync sync;
  feed(sync, clock, 5, 0.0, 0.0, 3);  // 0.4 s
  const auto& fit = sync.fit();
  EXPECT_TRUE(fit.valid);
  EXPECT_FALSE(fit.drift_fitted);
  EXPECT_FALSE(fit.converged);
  EXPECT_EQ(fit.drift, 0.0);
  const std::int64_t centre = fit.centre_device_ns;
  // 100 ppm over +-0.2 s is 20 us on top of the jitter.
  EXPECT_NEAR(static_cast<double>(fit.to_host(centre)), clock.host_at(centre), fit.offset_bound_ns + 40'000.0);
}

TEST(ClockSyncFit, WindowSlidesAndResetForgets) {
  const TrueClock clock{10e-6, 1e9};
  ClockSync sync;
  feed(sync, clock, 300, 0.0, 0.0, 5);
  EXPECT_EQ(sync.size(), ClockSync::kCapacity);
  EXPECT_EQ(sync.fit().exchanges, ClockSync::kCapacity);
  EXPECT_LE(sync.fit().window_ns, static_cast<std::int64_t>(ClockSync::kCapacity) * 100'000'000);
  sync.reset();
  EXPECT_FALSE(sync.fit().valid);
  EXPECT_EQ(sync.size(), 0u);
}

}  // namespace
