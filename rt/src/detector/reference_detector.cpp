// Constructor, the per-frame driver and the per-pixel stages (colour plane, 3x3 filter,
// integral image). The rectangle search and the scoring live in their own files.
#include "dartcatch/rt/detector/reference_detector.hpp"

#include <algorithm>

#include "detector/dart_colour.hpp"

namespace dartcatch::rt {

namespace {

std::size_t area(int w, int h) {
  return static_cast<std::size_t>(std::max(w, 0)) * static_cast<std::size_t>(std::max(h, 0));
}

}  // namespace

ReferenceDetector::ReferenceDetector(const DetectorConfig& config, int max_width, int max_height)
    : config_(config),
      // A leaf side below 1 or a pixel floor below 1 would make the search degenerate (no
      // leaves, or every empty rectangle a leaf); clamping keeps detect() total.
      leaf_size_(std::max(config.leaf_size, 1)),
      min_pixels_(std::max(config.min_pixels, 1)),
      max_candidates_(std::clamp(config.max_candidates, 0, kMaxLeaves)),
      max_width_(std::max(max_width, 0)),
      max_height_(std::max(max_height, 0)),
      mask_(area(max_width_ - 1, max_height_ - 1), 0),
      filtered_(area(max_width_ - 1, max_height_ - 1), 0),
      integral_(area(max_width_, max_height_), 0),
      candidates_(static_cast<std::size_t>(max_candidates_)),
      stack_(kMaxStack),
      leaves_(kMaxLeaves),
      group_(kMaxLeaves, 0),
      group_box_(kMaxLeaves),
      scored_(kMaxLeaves) {}

std::span<const Candidate> ReferenceDetector::detect(const BayerView& image) {
  stats_ = DetectorStats{};
  candidate_count_ = 0;
  leaf_count_ = 0;
  plane_w_ = 0;
  plane_h_ = 0;
  if (image.width > max_width_ || image.height > max_height_) {
    stats_.truncated = true;
    return {};
  }
  if (image.width < 2 || image.height < 2 || image.data == nullptr) return {};
  plane_w_ = image.width - 1;
  plane_h_ = image.height - 1;

  classify(image);
  filter_3x3();
  build_integral();
  split_into_leaves();
  stats_.regions = leaf_count_;

  const int groups = group_leaves();
  int scored = 0;
  for (int g = 0; g < groups; ++g) {
    if (score_region(group_box_[g], image.offset_x, image.offset_y, scored_[scored])) ++scored;
  }
  order_candidates(scored);
  return {candidates_.data(), candidate_count_};
}

void ReferenceDetector::classify(const BayerView& image) {
  int count = 0;
  for (int j = 0; j < plane_h_; ++j) {
    // Which row of the window holds R depends on the SENSOR row parity, so any offset works.
    const int py = (j + image.offset_y) & 1;
    const std::uint8_t* r_row = image.row(j + py);
    const std::uint8_t* b_row = image.row(j + 1 - py);
    std::uint8_t* out = mask_.data() + static_cast<std::size_t>(j) * plane_w_;
    for (int i = 0; i < plane_w_; ++i) {
      const int px = (i + image.offset_x) & 1;
      const detail::WindowColour c{
          2 * r_row[i + px],
          r_row[i + 1 - px] + b_row[i + px],
          2 * b_row[i + 1 - px],
      };
      const bool dart = detail::is_dart_colour(c, config_);
      out[i] = dart ? 1 : 0;
      count += dart ? 1 : 0;
    }
  }
  stats_.dart_pixels = count;
}

void ReferenceDetector::filter_3x3() {
  int count = 0;
  for (int j = 0; j < plane_h_; ++j) {
    const int j0 = std::max(j - 1, 0), j1 = std::min(j + 1, plane_h_ - 1);
    for (int i = 0; i < plane_w_; ++i) {
      const std::size_t at = static_cast<std::size_t>(j) * plane_w_ + i;
      std::uint8_t keep = 0;
      if (mask_[at] != 0) {
        const int i0 = std::max(i - 1, 0), i1 = std::min(i + 1, plane_w_ - 1);
        int neighbours = 0;  // out-of-plane neighbours count as 0, so clipping is exact
        for (int y = j0; y <= j1; ++y) {
          const std::uint8_t* row = mask_.data() + static_cast<std::size_t>(y) * plane_w_;
          for (int x = i0; x <= i1; ++x) neighbours += row[x];
        }
        keep = neighbours >= config_.min_neighbours ? 1 : 0;
      }
      filtered_[at] = keep;
      count += keep;
    }
  }
  stats_.filtered_pixels = count;
}

void ReferenceDetector::build_integral() {
  const std::size_t stride = static_cast<std::size_t>(plane_w_) + 1;
  std::fill_n(integral_.begin(), stride, 0);
  for (int j = 0; j < plane_h_; ++j) {
    const std::uint8_t* row = filtered_.data() + static_cast<std::size_t>(j) * plane_w_;
    const std::int32_t* above = integral_.data() + static_cast<std::size_t>(j) * stride;
    std::int32_t* here = integral_.data() + static_cast<std::size_t>(j + 1) * stride;
    std::int32_t row_sum = 0;
    here[0] = 0;
    for (int i = 0; i < plane_w_; ++i) {
      row_sum += row[i];
      here[i + 1] = above[i + 1] + row_sum;
    }
  }
}

int ReferenceDetector::count(const Rect& r) const {
  const std::size_t stride = static_cast<std::size_t>(plane_w_) + 1;
  auto at = [&](int x, int y) { return integral_[static_cast<std::size_t>(y) * stride + x]; };
  return at(r.x1, r.y1) - at(r.x0, r.y1) - at(r.x1, r.y0) + at(r.x0, r.y0);
}

}  // namespace dartcatch::rt
