#pragma once
// The production detector: the same function as ReferenceDetector (docs/detector.md), bit for
// bit — the same candidates, scores, positions and stats — computed with vectorised per-pixel
// stages fused row by row, a bit-packed filtered plane and an integral image that stores only
// rows which change (docs/detector.md, "The fast detector"). One instance per worker thread;
// every buffer is sized at construction, detect() does not allocate, lock or throw.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "dartcatch/drivers/bayer_image.hpp"
#include "dartcatch/drivers/sensor_window.hpp"
#include "dartcatch/rt/detector/candidate.hpp"
#include "dartcatch/rt/detector/detector_config.hpp"
#include "dartcatch/rt/detector/detector_stats.hpp"
#include "dartcatch/rt/detector/kernel_level.hpp"

namespace dartcatch::rt {

namespace detail {
class CandidateSearch;
struct RowKernels;
struct ColourThresholds;
}  // namespace detail

class FastDetector {
 public:
  // `level` must run on this CPU (kernel_level_runs_here); a level that does not is replaced by
  // best_kernel_level() and level() tells which one runs.
  FastDetector(const DetectorConfig& config, int max_width, int max_height,
               KernelLevel level = best_kernel_level());
  ~FastDetector();
  FastDetector(FastDetector&&) noexcept;
  FastDetector& operator=(FastDetector&&) noexcept;
  FastDetector(const FastDetector&) = delete;
  FastDetector& operator=(const FastDetector&) = delete;

  // Candidates of one mosaic window (a full frame or a partial-readout frame), best first, in
  // sensor coordinates; valid until the next call. Same contract as ReferenceDetector::detect.
  std::span<const Candidate> detect(const BayerView& image);
  // ROI mode: only the part of `window` (sensor coordinates) that `image` holds, clipped to it.
  std::span<const Candidate> detect(const BayerView& image, const SensorWindow& window) {
    return detect(crop(image, window));
  }

  const DetectorStats& stats() const { return stats_; }
  const DetectorConfig& config() const { return config_; }
  KernelLevel level() const { return level_; }

  // The filtered plane of the last detect() (docs/detector.md step 4), for tests and tools:
  // plane_width() x plane_height() pixels, 1 bit each.
  int plane_width() const { return plane_w_; }
  int plane_height() const { return plane_h_; }
  bool filtered(int i, int j) const {
    return ((filtered_bits_[static_cast<std::size_t>(j) * words_per_row_ + (i >> 6)] >> (i & 63)) & 1u) != 0;
  }

 public:
  // Integral columns [lo, hi] of the last plane: from its first filtered column to one past
  // its last ({0, 0} when none); the integral rows hold only these.
  struct ColumnSpan {
    int lo, hi;
  };

 private:
  void run_pixel_stages(const BayerView& image);
  ColumnSpan filtered_span();
  void append_integral_row(int j);

  DetectorConfig config_;
  KernelLevel level_;
  const detail::RowKernels* kernels_;
  std::unique_ptr<detail::ColourThresholds> thresholds_;
  int min_neighbours_ = 0;
  int max_width_, max_height_;
  int plane_w_ = 0, plane_h_ = 0;
  std::size_t words_per_row_ = 0;
  DetectorStats stats_{};

  // Three rolling rows of the dart mask (bytes, zero-padded on both sides) feed the 3x3 filter.
  std::vector<std::uint8_t> mask_rows_;
  std::size_t mask_stride_ = 0;
  std::vector<std::uint64_t> filtered_bits_;
  std::vector<std::int32_t> kept_per_row_;  // filtered pixels of each plane row
  std::vector<std::uint64_t> column_any_;   // one plane row of words: columns filtered in any row
  // Integral image rows, stored only when a row adds filtered pixels and only over span_:
  // integral row y (entries for [0, y) rows) is integral_rows_[row_of_[y]].
  std::vector<std::int32_t> integral_rows_;
  std::vector<std::int32_t> row_of_;
  int stored_rows_ = 0;
  ColumnSpan span_{0, 0};
  std::unique_ptr<detail::CandidateSearch> search_;
};

}  // namespace dartcatch::rt
