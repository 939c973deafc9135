// Constructor, the per-frame driver and the per-pixel stages (colour plane, 3x3 filter,
// integral image) in plain C++. Steps 6-9 are the shared CandidateSearch.
#include "dartcatch/rt/detector/reference_detector.hpp"

#include <algorithm>

#include "detector/candidate_search.hpp"
#include "detector/dart_colour.hpp"

namespace dartcatch::rt {

namespace {

std::size_t area(int w, int h) {
  return static_cast<std::size_t>(std::max(w, 0)) * static_cast<std::size_t>(std::max(h, 0));
}

}  // namespace

// The reference's view of its planes for the shared candidate search.
class ReferencePlane {
 public:
  ReferencePlane(const std::uint8_t* filtered, const std::int32_t* integral, int w, int h)
      : filtered_(filtered), integral_(integral), w_(w), h_(h) {}
  int width() const { return w_; }
  int height() const { return h_; }
  int count(const detail::PlaneRect& r) const {
    const std::size_t stride = static_cast<std::size_t>(w_) + 1;
    auto at = [&](int x, int y) { return integral_[static_cast<std::size_t>(y) * stride + x]; };
    return at(r.x1, r.y1) - at(r.x0, r.y1) - at(r.x1, r.y0) + at(r.x0, r.y0);
  }
  template <class F>
  void for_each_filtered(int j, int x0, int x1, F&& f) const {
    const std::uint8_t* row = filtered_ + static_cast<std::ptrdiff_t>(j) * w_;
    for (int i = x0; i < x1; ++i) {
      if (row[i] != 0) f(i);
    }
  }

 private:
  const std::uint8_t* filtered_;
  const std::int32_t* integral_;
  int w_, h_;
};

static_assert(ReferenceDetector::kMaxLeaves == detail::CandidateSearch::kMaxLeaves);
static_assert(ReferenceDetector::kMaxStack == detail::CandidateSearch::kMaxStack);

ReferenceDetector::ReferenceDetector(const DetectorConfig& config, int max_width, int max_height)
    : config_(config),
      colour_(detail::safe_colour_config(config)),
      max_width_(std::max(max_width, 0)),
      max_height_(std::max(max_height, 0)),
      mask_(area(max_width_ - 1, max_height_ - 1), 0),
      filtered_(area(max_width_ - 1, max_height_ - 1), 0),
      integral_(area(max_width_, max_height_), 0),
      search_(std::make_unique<detail::CandidateSearch>(config)) {}

ReferenceDetector::~ReferenceDetector() = default;
ReferenceDetector::ReferenceDetector(ReferenceDetector&&) noexcept = default;
ReferenceDetector& ReferenceDetector::operator=(ReferenceDetector&&) noexcept = default;

std::span<const Candidate> ReferenceDetector::detect(const BayerView& image) {
  stats_ = DetectorStats{};
  search_->clear();
  const detail::PlaneSize plane_size = detail::plane_of(image, max_width_, max_height_, stats_);
  plane_w_ = plane_size.width;
  plane_h_ = plane_size.height;
  if (plane_size.empty()) return {};

  classify(image);
  filter_3x3();
  build_integral();
  const ReferencePlane plane(filtered_.data(), integral_.data(), plane_w_, plane_h_);
  return search_->run(plane, image.offset_x, image.offset_y, stats_);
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
      const bool dart = detail::is_dart_colour(c, colour_);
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

}  // namespace dartcatch::rt
