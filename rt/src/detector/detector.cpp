#include "dartcatch/rt/detector/detector.hpp"

#include <array>
#include <utility>

namespace dartcatch::rt {

namespace {

constexpr std::array<std::pair<DetectorImplementation, std::string_view>, 5> kNames = {{
    {DetectorImplementation::best, "best"},
    {DetectorImplementation::reference, "reference"},
    {DetectorImplementation::scalar, "scalar"},
    {DetectorImplementation::avx2, "avx2"},
    {DetectorImplementation::avx512, "avx512"},
}};

std::variant<FastDetector, ReferenceDetector> make(const DetectorConfig& config, int w, int h,
                                                   DetectorImplementation implementation) {
  switch (implementation) {
    case DetectorImplementation::reference:
      return std::variant<FastDetector, ReferenceDetector>(std::in_place_type<ReferenceDetector>, config, w, h);
    case DetectorImplementation::scalar:
      return FastDetector(config, w, h, KernelLevel::scalar);
    case DetectorImplementation::avx2:
      return FastDetector(config, w, h, KernelLevel::avx2);
    case DetectorImplementation::avx512:
      return FastDetector(config, w, h, KernelLevel::avx512);
    case DetectorImplementation::best:
      break;
  }
  return FastDetector(config, w, h, best_kernel_level());
}

}  // namespace

std::string_view detector_implementation_name(DetectorImplementation implementation) {
  for (const auto& [value, name] : kNames) {
    if (value == implementation) return name;
  }
  return "unknown";
}

std::optional<DetectorImplementation> parse_detector_implementation(std::string_view name) {
  for (const auto& [value, known] : kNames) {
    if (known == name) return value;
  }
  return std::nullopt;
}

std::string_view detector_implementation_choices() { return "best|reference|scalar|avx2|avx512"; }

Detector::Detector(const DetectorConfig& config, int max_width, int max_height,
                   DetectorImplementation implementation)
    : impl_(make(config, max_width, max_height, implementation)) {}

std::string_view Detector::running() const {
  if (const auto* fast = std::get_if<FastDetector>(&impl_)) return kernel_level_name(fast->level());
  return "reference";
}

}  // namespace dartcatch::rt
