#pragma once
// The benchmark's input: stereo pairs rendered by the simulator with the dart mid-flight, and
// for each camera the 128x128 window a predictor would ask for around the dart.
#include <array>
#include <vector>

#include "dartcatch/drivers/bayer_image.hpp"
#include "dartcatch/drivers/sensor_window.hpp"

namespace dartcatch::bench {

inline constexpr int kRoiSide = 128;

struct BenchPair {
  std::array<BayerImage, 2> image;
  std::array<SensorWindow, 2> roi;          // kRoiSide square (clipped to the sensor), even offsets
  std::array<bool, 2> dart_projected_in{};  // the flight's centre projects inside the image
};

// `count` pairs from a fixed-seed default scene (noise and textured background on), spread over
// its throws, each at a trigger time where the flight is in both views when the scene allows.
std::vector<BenchPair> render_bench_pairs(int count);

}  // namespace dartcatch::bench
