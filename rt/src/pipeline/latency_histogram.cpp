#include "dartcatch/rt/pipeline/latency_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace dartcatch::rt {

void LatencyHistogram::add(std::int64_t ns) noexcept {
  ns = std::max<std::int64_t>(ns, 0);
  const std::int64_t us = ns / 1000;
  std::size_t bin;
  if (us < kFine) {
    bin = static_cast<std::size_t>(us);
  } else if (us < 100'000) {
    bin = static_cast<std::size_t>(kFine + (us - kFine) / 100);
  } else {
    bin = kFine + kCoarse;
  }
  ++bins_[bin];
  ++count_;
  max_ns_ = std::max(max_ns_, ns);
}

double LatencyHistogram::percentile_us(double q) const noexcept {
  if (count_ == 0) return 0.0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < bins_.size(); ++b) {
    seen += bins_[b];
    if (seen >= std::max<std::uint64_t>(rank, 1)) {
      if (b == kFine + kCoarse) return max_us();  // overflow: only the maximum is known
      const double upper = b < kFine ? static_cast<double>(b + 1)
                                     : static_cast<double>(kFine + (b - kFine + 1) * 100);
      return std::min(upper, max_us());
    }
  }
  return max_us();
}

void LatencyHistogram::merge(const LatencyHistogram& other) noexcept {
  for (std::size_t b = 0; b < bins_.size(); ++b) bins_[b] += other.bins_[b];
  count_ += other.count_;
  max_ns_ = std::max(max_ns_, other.max_ns_);
}

}  // namespace dartcatch::rt
