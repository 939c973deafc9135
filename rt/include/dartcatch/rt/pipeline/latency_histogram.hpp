#pragma once
// Latency distribution of one pipeline stage, kept by the thread that measures it: fixed bins
// (1 µs up to 1 ms, 100 µs up to 100 ms, then overflow), the exact maximum, no allocation.
// Percentiles are read as the upper edge of their bin (so never optimistic by more than a bin).
#include <array>
#include <cstdint>

namespace dartcatch::rt {

class LatencyHistogram {
 public:
  void add(std::int64_t ns) noexcept;
  std::uint64_t count() const noexcept { return count_; }
  // Percentile q in [0, 1], in µs; 0 when empty.
  double percentile_us(double q) const noexcept;
  double max_us() const noexcept { return 1e-3 * static_cast<double>(max_ns_); }
  void merge(const LatencyHistogram& other) noexcept;

 private:
  static constexpr int kFine = 1000;    // [0, 1 ms) in 1 µs bins
  static constexpr int kCoarse = 990;   // [1 ms, 100 ms) in 100 µs bins
  std::array<std::uint32_t, kFine + kCoarse + 1> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace dartcatch::rt
