#pragma once
// The paper's image analysis in plain C++: the specification every fast kernel must match bit
// for bit. One instance per worker thread; buffers are sized at construction, detect() does not
// allocate.
#include <cstdint>
#include <span>
#include <vector>

#include "dartcatch/drivers/bayer_image.hpp"
#include "dartcatch/rt/detector/candidate.hpp"
#include "dartcatch/rt/detector/detector_config.hpp"

namespace dartcatch::rt {

struct DetectorStats {
  int dart_pixels = 0;      // after classification
  int filtered_pixels = 0;  // after the 3x3 filter
  int regions = 0;          // leaf rectangles examined
  bool truncated = false;   // more regions or candidates than capacity
};

class ReferenceDetector {
 public:
  ReferenceDetector(const DetectorConfig& config, int max_width, int max_height);

  // Candidates of one mosaic window (full frame or ROI), best first; valid until the next call.
  // A window larger than the construction size yields no candidates and stats().truncated.
  std::span<const Candidate> detect(const BayerView& image);
  const DetectorStats& stats() const { return stats_; }
  const DetectorConfig& config() const { return config_; }

  // Intermediate planes of the last detect(), (width-1) x (height-1), for tests and tools.
  std::span<const std::uint8_t> dart_mask() const { return {mask_.data(), plane_size()}; }
  std::span<const std::uint8_t> filtered_mask() const { return {filtered_.data(), plane_size()}; }
  int plane_width() const { return plane_w_; }
  int plane_height() const { return plane_h_; }

 private:
  std::size_t plane_size() const { return static_cast<std::size_t>(plane_w_) * plane_h_; }

  DetectorConfig config_;
  int max_width_, max_height_;
  int plane_w_ = 0, plane_h_ = 0;
  std::vector<std::uint8_t> mask_;
  std::vector<std::uint8_t> filtered_;
  std::vector<std::int32_t> integral_;
  std::vector<Candidate> candidates_;
  std::size_t candidate_count_ = 0;
  DetectorStats stats_{};
  // Scratch for the rectangle search and grouping (fixed capacity).
  struct Rect { int x0, y0, x1, y1; };
  std::vector<Rect> stack_;
  std::vector<Rect> leaves_;
  std::vector<int> group_;
};

}  // namespace dartcatch::rt
