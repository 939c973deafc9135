#include "dartcatch/rt/pipeline/doorbell.hpp"

#include <algorithm>
#include <immintrin.h>
#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include "dartcatch/rt/runtime/clock.hpp"

namespace dartcatch::rt {

namespace {

long futex(std::atomic<std::uint32_t>* word, int op, std::uint32_t value, const timespec* timeout) {
  return ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(word), op, value, timeout, nullptr, 0);
}

}  // namespace

void Doorbell::ring() noexcept {
  rung_.fetch_add(1, std::memory_order_release);
  if (sleeping_.load(std::memory_order_seq_cst) != 0) futex(&rung_, FUTEX_WAKE_PRIVATE, 1, nullptr);
}

bool Doorbell::wait(std::int64_t timeout_ns) noexcept {
  std::uint32_t now = rung_.load(std::memory_order_acquire);
  if (now != seen_) {
    seen_ = now;
    return true;
  }
  sleeping_.store(1, std::memory_order_seq_cst);
  // Re-check after announcing the sleep: a ring between the load and the store is not lost,
  // because FUTEX_WAIT returns at once when the word no longer holds `now`.
  const timespec timeout{static_cast<time_t>(timeout_ns / 1'000'000'000),
                         static_cast<long>(timeout_ns % 1'000'000'000)};
  futex(&rung_, FUTEX_WAIT_PRIVATE, now, &timeout);
  sleeping_.store(0, std::memory_order_relaxed);
  now = rung_.load(std::memory_order_acquire);
  const bool rung = now != seen_;
  seen_ = now;
  return rung;
}

bool Doorbell::wait_expecting(std::int64_t expected_ns, std::int64_t lead_ns, std::int64_t timeout_ns) noexcept {
  const std::int64_t start = monotonic_ns();
  const std::int64_t deadline = start + timeout_ns;
  const std::int64_t poll_from = expected_ns - lead_ns;
  if (start < poll_from) {
    if (wait(std::min(poll_from, deadline) - start)) return true;
  }
  const std::int64_t poll_until = std::min(expected_ns + lead_ns, deadline);
  for (std::int64_t now = monotonic_ns(); now < poll_until; now = monotonic_ns()) {
    const std::uint32_t rung = rung_.load(std::memory_order_acquire);
    if (rung != seen_) {
      seen_ = rung;
      return true;
    }
    _mm_pause();
  }
  return wait(std::max<std::int64_t>(deadline - monotonic_ns(), 0));
}

}  // namespace dartcatch::rt
