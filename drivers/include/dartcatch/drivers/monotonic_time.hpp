#pragma once
// Host CLOCK_MONOTONIC in int64 nanoseconds, the one time base of every driver (frames,
// trigger events, CAN stamps), and back to a timespec for absolute sleeps. vDSO calls: no
// syscall, fine on the hot path.
#include <cstdint>
#include <ctime>

namespace dartcatch::detail {

inline std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline timespec to_timespec(std::int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

}  // namespace dartcatch::detail
