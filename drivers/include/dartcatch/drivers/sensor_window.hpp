#pragma once
// A rectangle of the sensor in sensor pixel coordinates: what a camera reads out (partial
// readout) and what the detector processes (ROI mode). Both sides need the same notion, so it
// lives with the image types.
#include <algorithm>

#include "dartcatch/drivers/bayer_image.hpp"

namespace dartcatch {

struct SensorWindow {
  int x = 0;  // sensor column of the window's first pixel
  int y = 0;  // sensor row of the window's first pixel
  int width = 0;
  int height = 0;

  bool empty() const { return width <= 0 || height <= 0; }
  friend bool operator==(const SensorWindow&, const SensorWindow&) = default;
};

// The part of `window` (sensor coordinates) that `image` holds, as a view with the right sensor
// offsets. A window reaching past the image is clipped to it (the border-touching ROI case);
// one wholly outside gives an empty view (width or height 0, data null).
inline BayerView crop(const BayerView& image, const SensorWindow& window) {
  const int x0 = std::max(window.x, image.offset_x);
  const int y0 = std::max(window.y, image.offset_y);
  const int x1 = std::min(window.x + std::max(window.width, 0), image.offset_x + image.width);
  const int y1 = std::min(window.y + std::max(window.height, 0), image.offset_y + image.height);
  if (x1 <= x0 || y1 <= y0 || image.data == nullptr) return BayerView{nullptr, 0, 0, image.stride, x0, y0};
  return BayerView{image.row(y0 - image.offset_y) + (x0 - image.offset_x), x1 - x0, y1 - y0,
                   image.stride, x0, y0};
}

}  // namespace dartcatch
