#pragma once
// The dart as seen by one camera during one exposure: projected primitives, spatially
// supersampled and averaged over time samples (motion blur), as a premultiplied RGB + coverage
// layer over the part of a sensor window the dart touches.
#include <cstdint>
#include <vector>

#include "dartcatch/drivers/camera_model.hpp"
#include "dartcatch/drivers/sim/scene.hpp"

namespace dartcatch::sim::detail {

struct SensorRect {
  int x = 0, y = 0, width = 0, height = 0;
  bool empty() const { return width <= 0 || height <= 0; }
};

struct DartLayer {
  SensorRect rect;           // sensor pixels covered (empty when no dart is in the window)
  std::vector<float> rgba;   // per pixel: premultiplied r, g, b (0..255) and coverage (0..1)
  const float* at(int sensor_x, int sensor_y) const {
    return rgba.data() + 4 * (static_cast<std::size_t>(sensor_y - rect.y) * rect.width +
                              static_cast<std::size_t>(sensor_x - rect.x));
  }
};

struct DartRasterSettings {
  int supersampling = 3;       // per axis
  int max_time_samples = 16;
  double max_step_px = 0.4;    // dart motion between time samples
};

// Everything visible of `throws` in [t0, t0 + exposure), clipped to `window`. A pixel's value
// depends only on the pixel, never on the window, so windows agree with the full frame.
DartLayer rasterise_darts(const CameraModel& camera, const DartGeometry& geometry,
                          const std::vector<Throw>& throws, std::int64_t t0_ns,
                          std::int64_t exposure_ns, const SensorRect& window,
                          const DartRasterSettings& settings = {});

}  // namespace dartcatch::sim::detail
