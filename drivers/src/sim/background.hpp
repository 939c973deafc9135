#pragma once
// The static scene behind the dart, painted once per camera at full sensor size.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace dartcatch::sim::detail {

struct BackgroundSpec {
  std::uint64_t seed = 1;
  int camera = 0;
  int width = 0, height = 0;
  int distractors = 0;
  // Image points the scene's darts pass through; distractors keep away from them.
  std::vector<Eigen::Vector2d> flight_path_px;
  double distractor_clearance_px = 60.0;
};

// Interleaved RGB, row-major, width*height*3 bytes.
std::vector<std::uint8_t> paint_background(const BackgroundSpec& spec);

}  // namespace dartcatch::sim::detail
