// crop(): the part of a sensor window that an image holds, as a view with the right sensor
// offsets; clipped at every side, empty (null data) when nothing is left, correct for images
// that are themselves partial readouts at an offset.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "dartcatch/drivers/bayer_image.hpp"
#include "dartcatch/drivers/sensor_window.hpp"

namespace dartcatch {
namespace {

// A readout at sensor (ox, oy) whose every byte encodes its sensor position, with row padding,
// so a wrong pointer or stride shows as a wrong value.
struct Readout {
  int ox, oy, width, height;
  std::ptrdiff_t stride;
  std::vector<std::uint8_t> bytes;
  Readout(int ox_, int oy_, int w, int h, int padding)
      : ox(ox_), oy(oy_), width(w), height(h), stride(w + padding),
        bytes(static_cast<std::size_t>(stride) * static_cast<std::size_t>(h), 0xEE) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) bytes[static_cast<std::size_t>(y * stride + x)] = value_at_sensor(x + ox, y + oy);
  }
  static std::uint8_t value_at_sensor(int sx, int sy) { return static_cast<std::uint8_t>((sx * 7 + sy * 31) & 0xFF); }
  BayerView view() const { return {bytes.data(), width, height, stride, ox, oy}; }
};

void expect_view(const BayerView& v, int x, int y, int w, int h, const Readout& source) {
  ASSERT_NE(v.data, nullptr);
  EXPECT_EQ(v.offset_x, x);
  EXPECT_EQ(v.offset_y, y);
  EXPECT_EQ(v.width, w);
  EXPECT_EQ(v.height, h);
  EXPECT_EQ(v.stride, source.stride) << "a crop shares the image's rows";
  for (int j = 0; j < v.height; ++j)
    for (int i = 0; i < v.width; ++i)
      ASSERT_EQ(v.at(i, j), Readout::value_at_sensor(i + v.offset_x, j + v.offset_y)) << i << "," << j;
}

void expect_empty(const BayerView& v) {
  EXPECT_EQ(v.data, nullptr);
  EXPECT_TRUE(v.width <= 0 || v.height <= 0) << v.width << "x" << v.height;
}

TEST(SensorWindow, EmptyAndEquality) {
  EXPECT_TRUE((SensorWindow{}).empty());
  EXPECT_TRUE((SensorWindow{5, 5, 0, 10}).empty());
  EXPECT_TRUE((SensorWindow{5, 5, 10, 0}).empty());
  EXPECT_TRUE((SensorWindow{5, 5, -3, 10}).empty());
  EXPECT_TRUE((SensorWindow{5, 5, 10, -1}).empty());
  EXPECT_FALSE((SensorWindow{5, 5, 1, 1}).empty());
  EXPECT_EQ((SensorWindow{1, 2, 3, 4}), (SensorWindow{1, 2, 3, 4}));
  EXPECT_NE((SensorWindow{1, 2, 3, 4}), (SensorWindow{1, 2, 3, 5}));
  EXPECT_NE((SensorWindow{0, 2, 3, 4}), (SensorWindow{1, 2, 3, 4}));
}

TEST(SensorWindow, WindowInsideTheImageKeepsItsOffsetsAndPixels) {
  const Readout full(0, 0, 100, 80, 13);
  expect_view(crop(full.view(), {10, 20, 30, 40}), 10, 20, 30, 40, full);
  expect_view(crop(full.view(), {11, 21, 31, 41}), 11, 21, 31, 41, full);  // odd offsets and sizes
  expect_view(crop(full.view(), {0, 0, 100, 80}), 0, 0, 100, 80, full);    // the whole image
  expect_view(crop(full.view(), {99, 79, 1, 1}), 99, 79, 1, 1, full);      // the last pixel
  expect_view(crop(full.view(), {42, 3, 1, 70}), 42, 3, 1, 70, full);      // 1-pixel strips
  expect_view(crop(full.view(), {2, 33, 90, 1}), 2, 33, 90, 1, full);
}

TEST(SensorWindow, ClippedAtEachSideAndCorner) {
  const Readout full(0, 0, 100, 80, 3);
  expect_view(crop(full.view(), {-5, 10, 20, 20}), 0, 10, 15, 20, full);    // left
  expect_view(crop(full.view(), {90, 10, 20, 20}), 90, 10, 10, 20, full);   // right
  expect_view(crop(full.view(), {10, -7, 20, 20}), 10, 0, 20, 13, full);    // top
  expect_view(crop(full.view(), {10, 70, 20, 20}), 10, 70, 20, 10, full);   // bottom
  expect_view(crop(full.view(), {-3, -4, 10, 10}), 0, 0, 7, 6, full);       // top-left
  expect_view(crop(full.view(), {95, 75, 10, 10}), 95, 75, 5, 5, full);     // bottom-right
  expect_view(crop(full.view(), {95, -2, 10, 10}), 95, 0, 5, 8, full);      // top-right
  expect_view(crop(full.view(), {-1, 77, 10, 10}), 0, 77, 9, 3, full);      // bottom-left
  expect_view(crop(full.view(), {-50, -50, 300, 300}), 0, 0, 100, 80, full);  // larger on every side
}

TEST(SensorWindow, NothingLeftGivesAnEmptyViewWithoutData) {
  const Readout full(0, 0, 100, 80, 0);
  expect_empty(crop(full.view(), {100, 10, 5, 5}));   // starts just past the right edge
  expect_empty(crop(full.view(), {-5, 10, 5, 5}));    // ends just before the left edge
  expect_empty(crop(full.view(), {10, 80, 5, 5}));    // below
  expect_empty(crop(full.view(), {10, -5, 5, 5}));    // above
  expect_empty(crop(full.view(), {500, 500, 5, 5}));  // far away
  expect_empty(crop(full.view(), {10, 10, 0, 5}));    // zero width
  expect_empty(crop(full.view(), {10, 10, 5, 0}));    // zero height
  expect_empty(crop(full.view(), {10, 10, -5, 5}));   // negative sizes are empty, not flipped
  expect_empty(crop(full.view(), {10, 10, 5, -5}));
  expect_empty(crop(BayerView{}, {0, 0, 10, 10}));    // an empty image
  expect_empty(crop(BayerView{nullptr, 100, 80, 100, 0, 0}, {0, 0, 10, 10}));  // a size without data
}

// A partial readout at an offset: the window is in sensor coordinates, not the readout's.
TEST(SensorWindow, ImagesThatAlreadyHaveAnOffset) {
  const Readout readout(200, 150, 64, 48, 7);
  expect_view(crop(readout.view(), {210, 160, 20, 10}), 210, 160, 20, 10, readout);
  expect_view(crop(readout.view(), {211, 151, 19, 9}), 211, 151, 19, 9, readout);     // odd inside
  expect_view(crop(readout.view(), {190, 140, 20, 20}), 200, 150, 10, 10, readout);   // clipped top-left
  expect_view(crop(readout.view(), {250, 190, 40, 40}), 250, 190, 14, 8, readout);    // clipped bottom-right
  expect_view(crop(readout.view(), {0, 0, 1000, 1000}), 200, 150, 64, 48, readout);   // covers it all
  expect_empty(crop(readout.view(), {0, 0, 200, 150}));    // ends exactly where the readout starts
  expect_empty(crop(readout.view(), {264, 150, 10, 10}));  // starts exactly where it ends
  expect_empty(crop(readout.view(), {10, 10, 50, 50}));    // on the sensor but not in this readout
  // Odd readout offsets and negative ones (sensor coordinates are just integers here).
  const Readout odd(-5, 3, 21, 17, 2);
  expect_view(crop(odd.view(), {-10, 0, 8, 8}), -5, 3, 3, 5, odd);
  expect_view(crop(odd.view(), {0, 4, 100, 100}), 0, 4, 16, 16, odd);
}

// Cropping a crop is cropping to the intersection of the windows.
TEST(SensorWindow, CropOfACropIsTheIntersection) {
  const Readout full(0, 0, 120, 90, 5);
  const SensorWindow a{10, 5, 60, 50}, b{40, 30, 70, 70};
  const BayerView twice = crop(crop(full.view(), a), b);
  expect_view(twice, 40, 30, 30, 25, full);
  const BayerView other_order = crop(crop(full.view(), b), a);
  expect_view(other_order, 40, 30, 30, 25, full);
  EXPECT_EQ(twice.data, other_order.data);
  expect_empty(crop(crop(full.view(), {0, 0, 10, 10}), {20, 20, 10, 10}));
}

}  // namespace
}  // namespace dartcatch
