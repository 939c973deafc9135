// FastDetector: the per-pixel stages fused row by row through the level's row kernels, a
// bit-packed filtered plane and an integral image holding only the rows that change; then the
// shared candidate search (docs/detector.md, "The fast detector").
#include "dartcatch/rt/detector/fast_detector.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>

#include "detector/candidate_search.hpp"
#include "detector/row_kernels.hpp"

namespace dartcatch::rt {

namespace {

// Zero bytes kept before and after every mask row, so the 3x3 filter's vector loads at i - 1
// and i + 1 never leave the row's buffer.
constexpr std::size_t kMaskPad = 64;
constexpr int kMaskSlots = 4;  // three rolling rows and one row of zeros (PixelRowsJob::mask)

std::size_t round_up(std::size_t n, std::size_t to) { return (n + to - 1) / to * to; }

// kRunningCounts[b][k]: set bits of byte b among bits 0..k.
constexpr std::array<std::array<std::uint8_t, 8>, 256> make_running_counts() {
  std::array<std::array<std::uint8_t, 8>, 256> t{};
  for (int b = 0; b < 256; ++b) {
    int run = 0;
    for (int k = 0; k < 8; ++k) {
      run += (b >> k) & 1;
      t[static_cast<std::size_t>(b)][static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(run);
    }
  }
  return t;
}
constexpr auto kRunningCounts = make_running_counts();
// A window this small has its rows a sensor width apart, which the hardware prefetchers follow
// poorly: processed as it came, a 128x128 window of a cold full frame paid ~17 us of miss
// latency per pair. Its first rows are read up front (the loads overlap each other), and every
// later row is prefetched kSmallWindowLeadRows rows ahead of its classification, so its misses
// overlap the work on the rows before it (cold pair, same run: 9.2 us reading the whole window
// first, 7.4-7.8 us with 16-32 rows of lead; docs/benchmarks.md). A full frame is contiguous
// and streamed by the prefetchers, so it gets neither.
constexpr std::size_t kSmallWindowBytes = 64 * 1024;
constexpr int kSmallWindowLeadRows = 16;

void read_first_rows(const BayerView& image, int rows) {
  std::uint32_t sum = 0;
  for (int y = 0; y < std::min(rows, image.height); ++y) {
    const std::uint8_t* row = image.row(y);
    for (int x = 0; x < image.width; x += 64) sum += row[x];
    sum += row[image.width - 1];  // the row's last line, when it starts mid-line
  }
  asm volatile("" : : "r"(sum));  // the loads are the point: keep them
}

}  // namespace

// The fast detector's filtered plane for the shared candidate search. Its integral rows cover
// only the columns [span.lo, span.hi] of the filtered pixels' span: left of it every integral
// value is 0 and right of it every value is the one at span.hi, so a clamped column reads the
// exact value.
class FastPlane {
 public:
  FastPlane(const std::uint64_t* bits, std::size_t words_per_row, const std::int32_t* rows,
            const std::int32_t* row_of, FastDetector::ColumnSpan span, int w, int h)
      : bits_(bits), words_per_row_(words_per_row), rows_(rows), row_of_(row_of), span_(span), w_(w), h_(h) {}
  int width() const { return w_; }
  int height() const { return h_; }
  int count(const detail::PlaneRect& r) const {
    const std::int32_t* top = row(r.y0);
    const std::int32_t* bottom = row(r.y1);
    const int x0 = column(r.x0);
    const int x1 = column(r.x1);
    return bottom[x1] - bottom[x0] - top[x1] + top[x0];
  }
  template <class F>
  void for_each_filtered(int j, int x0, int x1, F&& f) const {
    const std::uint64_t* words = bits_ + static_cast<std::size_t>(j) * words_per_row_;
    for (int w = x0 >> 6; w <= (x1 - 1) >> 6; ++w) {
      std::uint64_t word = words[w];
      const int base = w * 64;
      if (base < x0) word &= ~0ull << (x0 - base);
      if (x1 - base < 64) word &= (1ull << (x1 - base)) - 1;
      while (word != 0) {
        f(base + std::countr_zero(word));
        word &= word - 1;
      }
    }
  }

 private:
  int column(int x) const { return std::clamp(x, span_.lo, span_.hi) - span_.lo; }
  const std::int32_t* row(int y) const {
    return rows_ + static_cast<std::size_t>(row_of_[y]) * static_cast<std::size_t>(span_.hi - span_.lo + 1);
  }
  const std::uint64_t* bits_;
  std::size_t words_per_row_;
  const std::int32_t* rows_;
  const std::int32_t* row_of_;
  FastDetector::ColumnSpan span_;
  int w_, h_;
};

FastDetector::FastDetector(const DetectorConfig& config, int max_width, int max_height, KernelLevel level)
    : config_(config),
      level_(kernel_level_runs_here(level) ? level : best_kernel_level()),
      kernels_(&detail::row_kernels_for(level_)),
      max_width_(std::max(max_width, 0)),
      max_height_(std::max(max_height, 0)),
      search_(std::make_unique<detail::CandidateSearch>(config)) {
  const std::size_t plane_w = static_cast<std::size_t>(std::max(max_width_ - 1, 0));
  const std::size_t plane_h = static_cast<std::size_t>(std::max(max_height_ - 1, 0));
  mask_stride_ = kMaskPad + round_up(plane_w + kMaskPad, kMaskPad) + kMaskPad;
  mask_rows_.assign(mask_stride_ * kMaskSlots, 0);
  filtered_bits_.assign(std::max<std::size_t>(plane_h * ((plane_w + 63) / 64), 1), 0);
  integral_rows_.assign((plane_h + 1) * (plane_w + 1), 0);
  row_of_.assign(plane_h + 1, 0);
  kept_per_row_.assign(std::max<std::size_t>(plane_h, 1), 0);
  column_any_.assign(std::max<std::size_t>((plane_w + 63) / 64, 1), 0);
  thresholds_ = std::make_unique<detail::ColourThresholds>(detail::make_colour_thresholds(config));
  // The filter compares a 0..9 count: "at least k" for k <= 0 keeps every dart pixel, k >= 10 none.
  min_neighbours_ = std::clamp(config.min_neighbours, 0, 10);
}

FastDetector::~FastDetector() = default;
FastDetector::FastDetector(FastDetector&&) noexcept = default;
FastDetector& FastDetector::operator=(FastDetector&&) noexcept = default;

std::span<const Candidate> FastDetector::detect(const BayerView& image) {
  stats_ = DetectorStats{};
  search_->clear();
  const detail::PlaneSize plane_size = detail::plane_of(image, max_width_, max_height_, stats_);
  plane_w_ = plane_size.width;
  plane_h_ = plane_size.height;
  words_per_row_ = 0;
  if (plane_size.empty()) return {};
  words_per_row_ = (static_cast<std::size_t>(plane_w_) + 63) / 64;

  run_pixel_stages(image);
  const FastPlane plane(filtered_bits_.data(), words_per_row_, integral_rows_.data(), row_of_.data(), span_,
                        plane_w_, plane_h_);
  return search_->run(plane, image.offset_x, image.offset_y, stats_);
}

void FastDetector::run_pixel_stages(const BayerView& image) {
  const bool small = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) <= kSmallWindowBytes;
  if (small) read_first_rows(image, kSmallWindowLeadRows + 3);
  const detail::PixelRowsJob job{image.data,
                                 image.stride,
                                 plane_w_,
                                 plane_h_,
                                 image.offset_y & 1,
                                 image.offset_x & 1,
                                 thresholds_.get(),
                                 min_neighbours_,
                                 mask_rows_.data() + kMaskPad,
                                 mask_stride_,
                                 filtered_bits_.data(),
                                 words_per_row_,
                                 kept_per_row_.data(),
                                 small ? kSmallWindowLeadRows : 0};
  const detail::PixelRowsTotals totals = kernels_->pixel_rows(job);

  // Integral row 0 is all zeros; rows without filtered pixels share the row above them.
  span_ = filtered_span();
  std::fill_n(integral_rows_.begin(), span_.hi - span_.lo + 1, 0);
  stored_rows_ = 1;
  row_of_[0] = 0;
  for (int j = 0; j < plane_h_; ++j) {
    if (kept_per_row_[static_cast<std::size_t>(j)] > 0) {
      append_integral_row(j);
    } else {
      row_of_[j + 1] = row_of_[j];
    }
  }
  stats_.dart_pixels = totals.dart_pixels;
  stats_.filtered_pixels = totals.filtered_pixels;
}

FastDetector::ColumnSpan FastDetector::filtered_span() {
  // Which columns hold a filtered pixel in any row: the OR of the rows that kept one.
  std::uint64_t* any = column_any_.data();
  std::fill_n(any, words_per_row_, 0);
  for (int j = 0; j < plane_h_; ++j) {
    if (kept_per_row_[static_cast<std::size_t>(j)] == 0) continue;
    const std::uint64_t* words = filtered_bits_.data() + static_cast<std::size_t>(j) * words_per_row_;
    for (std::size_t w = 0; w < words_per_row_; ++w) any[w] |= words[w];
  }
  int lo = -1, hi = -1;
  for (std::size_t w = 0; w < words_per_row_; ++w) {
    if (any[w] == 0) continue;
    const int base = static_cast<int>(w) * 64;
    if (lo < 0) lo = base + std::countr_zero(any[w]);
    hi = base + 63 - std::countl_zero(any[w]);
  }
  if (lo < 0) return {0, 0};  // nothing filtered: every count is 0
  return {lo, hi + 1};
}

void FastDetector::append_integral_row(int j) {
  const std::size_t stride = static_cast<std::size_t>(span_.hi - span_.lo) + 1;
  const std::int32_t* above = integral_rows_.data() + static_cast<std::size_t>(row_of_[j]) * stride;
  std::int32_t* here = integral_rows_.data() + static_cast<std::size_t>(stored_rows_) * stride;
  row_of_[j + 1] = stored_rows_++;
  const std::uint64_t* words = filtered_bits_.data() + static_cast<std::size_t>(j) * words_per_row_;
  // here[k] is integral column span.lo + k: above[k] + (filtered pixels of row j in
  // [span.lo, span.lo + k)), none lying left of the span. 64 columns at a time from span.lo
  // (a funnel of two words), a byte at a time inside: the table gives the 8 running counts of a
  // byte, so the inner loop is eight independent adds.
  here[0] = above[0];
  std::int32_t run = 0;
  const int columns = span_.hi - span_.lo;
  for (int c = 0; c < columns; c += 64) {
    const int x = span_.lo + c;
    const std::size_t w = static_cast<std::size_t>(x >> 6);
    const int shift = x & 63;
    std::uint64_t word = words[w] >> shift;
    if (shift != 0 && w + 1 < words_per_row_) word |= words[w + 1] << (64 - shift);
    const int end = std::min(c + 64, columns);
    for (int k = c; k < end; k += 8, word >>= 8) {
      const auto byte = static_cast<std::uint8_t>(word & 0xFFu);
      const std::array<std::uint8_t, 8>& counts = kRunningCounts[byte];
      if (end - k >= 8) {
        // A whole byte: a fixed count, so the compiler makes it a few vector adds.
        for (std::size_t b = 0; b < 8; ++b) here[k + 1 + b] = above[k + 1 + b] + run + counts[b];
      } else {
        for (int b = 0; b < end - k; ++b) here[k + 1 + b] = above[k + 1 + b] + run + counts[static_cast<std::size_t>(b)];
      }
      run += counts[7];
    }
  }
}

}  // namespace dartcatch::rt
