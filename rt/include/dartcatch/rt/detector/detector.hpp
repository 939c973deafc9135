#pragma once
// The detector a pipeline runs: the fast detector at a chosen (or the best) kernel level, or the
// plain reference for comparison. Both give the same candidates bit for bit; the choice only
// changes speed, and it is made once, at construction.
#include <optional>
#include <span>
#include <string_view>
#include <variant>

#include "dartcatch/rt/detector/fast_detector.hpp"
#include "dartcatch/rt/detector/reference_detector.hpp"

namespace dartcatch::rt {

enum class DetectorImplementation : int { best = 0, reference, scalar, avx2, avx512 };

std::string_view detector_implementation_name(DetectorImplementation implementation);
// "best", "reference", "scalar", "avx2", "avx512".
std::optional<DetectorImplementation> parse_detector_implementation(std::string_view name);
// Names accepted by parse_detector_implementation, for help texts: "best|reference|...".
std::string_view detector_implementation_choices();

class Detector {
 public:
  // A kernel level this CPU lacks runs the best one it has (FastDetector); running() says which.
  Detector(const DetectorConfig& config, int max_width, int max_height,
           DetectorImplementation implementation = DetectorImplementation::best);

  std::span<const Candidate> detect(const BayerView& image) {
    return std::visit([&image](auto& d) { return d.detect(image); }, impl_);
  }
  std::span<const Candidate> detect(const BayerView& image, const SensorWindow& window) {
    return detect(crop(image, window));
  }
  const DetectorStats& stats() const {
    return std::visit([](const auto& d) -> const DetectorStats& { return d.stats(); }, impl_);
  }
  // What actually runs: "reference", "scalar", "avx2" or "avx512".
  std::string_view running() const;

 private:
  std::variant<FastDetector, ReferenceDetector> impl_;
};

}  // namespace dartcatch::rt
