#pragma once
// A thread's "wait for work": producers ring, the one consumer sleeps until rung or until a
// timeout. A futex on a counter: ring() is one atomic increment plus a wake only when the
// consumer sleeps; wait() returns at once when something was rung since the last wait.
// No allocation, no lock.
#include <atomic>
#include <cstdint>

namespace dartcatch::rt {

class Doorbell {
 public:
  void ring() noexcept;
  // Sleeps until ring() or timeout_ns; true when rung.
  bool wait(std::int64_t timeout_ns) noexcept;
  // As wait(), for a ring expected at CLOCK_MONOTONIC time `expected_ns`: sleeps until
  // `lead_ns` before it, then polls (no wake-up to pay when it comes) until `lead_ns` after it,
  // then sleeps again for the rest of timeout_ns.
  bool wait_expecting(std::int64_t expected_ns, std::int64_t lead_ns, std::int64_t timeout_ns) noexcept;

 private:
  std::atomic<std::uint32_t> rung_{0};
  std::atomic<std::uint32_t> sleeping_{0};
  std::uint32_t seen_ = 0;  // consumer's copy of rung_ at its last wake
};

}  // namespace dartcatch::rt
