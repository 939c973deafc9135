#pragma once
// The paper's image analysis in plain C++: the specification every fast kernel must match bit
// for bit. One instance per worker thread; buffers are sized at construction, detect() does not
// allocate.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "dartcatch/drivers/bayer_image.hpp"
#include "dartcatch/rt/detector/candidate.hpp"
#include "dartcatch/rt/detector/detector_config.hpp"
#include "dartcatch/rt/detector/detector_stats.hpp"
#include "dartcatch/drivers/sensor_window.hpp"

namespace dartcatch::rt {

namespace detail {
class CandidateSearch;
}

class ReferenceDetector {
 public:
  ReferenceDetector(const DetectorConfig& config, int max_width, int max_height);
  ~ReferenceDetector();
  ReferenceDetector(ReferenceDetector&&) noexcept;
  ReferenceDetector& operator=(ReferenceDetector&&) noexcept;

  // Candidates of one mosaic window (full frame or ROI), best first; valid until the next call.
  // A window larger than the construction size yields no candidates and stats().truncated.
  std::span<const Candidate> detect(const BayerView& image);
  // ROI mode: only the part of `window` (sensor coordinates) that `image` holds, clipped to it.
  std::span<const Candidate> detect(const BayerView& image, const SensorWindow& window) {
    return detect(crop(image, window));
  }
  const DetectorStats& stats() const { return stats_; }
  const DetectorConfig& config() const { return config_; }

  // Intermediate planes of the last detect(), (width-1) x (height-1), for tests and tools.
  std::span<const std::uint8_t> dart_mask() const { return {mask_.data(), plane_size()}; }
  std::span<const std::uint8_t> filtered_mask() const { return {filtered_.data(), plane_size()}; }
  int plane_width() const { return plane_w_; }
  int plane_height() const { return plane_h_; }

  // Fixed capacities (docs/detector.md): leaves of the rectangle search (and so groups), and the
  // explicit split stack (the split depth is logarithmic; 256 is never reached in practice).
  static constexpr int kMaxLeaves = 1024;
  static constexpr int kMaxStack = 256;

  // Integral image of filtered_mask() of the last detect(), (width) x (height) entries,
  // row-major with stride plane_width() + 1: entry (x, y) counts filtered pixels in [0,x) x [0,y).
  std::span<const std::int32_t> integral_image() const {
    return {integral_.data(), plane_w_ == 0 ? 0 : static_cast<std::size_t>(plane_w_ + 1) * (plane_h_ + 1)};
  }

 private:
  std::size_t plane_size() const { return static_cast<std::size_t>(plane_w_) * plane_h_; }

  void classify(const BayerView& image);
  void filter_3x3();
  void build_integral();

  DetectorConfig config_;
  DetectorConfig colour_;  // config_ with the colour thresholds made safe (docs/detector.md)
  int max_width_, max_height_;
  int plane_w_ = 0, plane_h_ = 0;
  std::vector<std::uint8_t> mask_;
  std::vector<std::uint8_t> filtered_;
  std::vector<std::int32_t> integral_;
  DetectorStats stats_{};
  std::unique_ptr<detail::CandidateSearch> search_;  // steps 6-9, shared with FastDetector
};

}  // namespace dartcatch::rt
